#!/usr/bin/env bash
# Every C and C++ source of the project is formatted as .clang-format says (clang-format 14,
# installed by scripts/setup.sh). Fix with:
#   clang-format -i $(git ls-files '*.cpp' '*.hpp' '*.h' '*.c' | grep -v '^tests/data/')
set -euo pipefail
: "${BAN_SOURCE_DIR:?}"
cd "$BAN_SOURCE_DIR"
format=$(command -v clang-format-14 || command -v clang-format || true)
[[ -n "$format" ]] || { echo "clang-format is not installed (scripts/setup.sh installs it)"; exit 1; }
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.c' | grep -v '^tests/data/')
else
  mapfile -t files < <(find include lib tools tests examples fuzz python -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.c' | grep -v '^tests/data/')
fi
((${#files[@]} > 100)) || { echo "only ${#files[@]} sources found"; exit 1; }
"$format" --dry-run --Werror "${files[@]}"
echo "${#files[@]} sources formatted as .clang-format says"
