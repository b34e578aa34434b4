#!/usr/bin/env bash
# Runs tests/blender/test_ban_blender.py in a headless Blender against the build tree's ban
# module, with the add-on installed the way a user installs it: copied into the add-ons folder of
# a fresh user scripts directory (BLENDER_USER_SCRIPTS). Exit 77 (ctest: skipped) when no
# `blender` is installed: `scripts/setup.sh` installs Debian's.
set -euo pipefail
: "${BAN_SOURCE_DIR:?}" "${PYTHONPATH:?}" "${BAN_DATA_DIR:?}"
if ! command -v blender >/dev/null; then
  echo "blender is not installed (apt-get install blender): skipping"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/scripts/addons"
cp -r "$BAN_SOURCE_DIR/blender/ban_blender" "$work/scripts/addons/"
out=${BAN_TEST_OUTPUT_DIR:-$work/out}
mkdir -p "$out"
# --python-exit-code: a script that raises makes Blender exit non-zero (it exits 0 otherwise).
BLENDER_USER_SCRIPTS="$work/scripts" blender -b --factory-startup --python-exit-code 1 \
  --python "$BAN_SOURCE_DIR/tests/blender/test_ban_blender.py" -- \
  --ban-python "$PYTHONPATH" --data "$BAN_DATA_DIR" --work "$work" --out "$out"
