#!/usr/bin/env bash
# Makes docs/blender-dope-sheet.png: a real screenshot of Blender's Dope Sheet after
# bpy.ops.ban.fill_gaps (see dope_sheet_screenshot.py). Needs blender and xvfb (apt-get install
# blender xvfb) and a build with the Python module. Usage: dope_sheet_screenshot.sh BUILD_DIR [OUT.png]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$(cd "${1:?build folder}" && pwd)
out=${2:-$root/docs/blender-dope-sheet.png}
data=${BAN_DATA_DIR:-$root/../shared/data}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/scripts/addons"
cp -r "$root/blender/ban_blender" "$work/scripts/addons/"
export BLENDER_USER_SCRIPTS="$work/scripts"
script="$root/blender/tools/dope_sheet_screenshot.py"
blender -b --factory-startup --python-exit-code 1 --python "$script" -- prepare \
  --ban-python "$build/python" --data "$data" --work "$work" >/dev/null
xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup --window-geometry 0 0 1600 1000 \
  "$work/filled.blend" --python-exit-code 1 --python "$script" -- shoot --png "$out" >/dev/null
echo "wrote $out"
