#!/usr/bin/env bash
# The torch-free core, checked three ways: (1) no core source or header it reaches includes a
# LibTorch header; (2) the ban executable links no LibTorch; (3) the commands that need no
# network run with the network backend and the torch command module made unloadable, while a
# network method and a torch command fail with an error naming the path they tried.
set -euo pipefail
: "${BAN_SOURCE_DIR:?}" "${BAN_CLI:?}" "${BAN_DATA_DIR:?}"
python3 "$BAN_SOURCE_DIR/tests/scripts/test_core_torch_free.py"
if ldd "$BAN_CLI" | grep -E "libtorch|libc10"; then echo "ban links LibTorch"; exit 1; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export BAN_BACKEND="$work/no-backend.so" BAN_TOOL_MODULE="$work/no-module.so"
clip="$BAN_DATA_DIR/cmu/running/02_03.amc"
asf="$BAN_DATA_DIR/cmu/asf/02.asf"
"$BAN_CLI" --version | grep -q "^0\."
"$BAN_CLI" info "$clip" --asf "$asf" >"$work/info.txt"
grep -q "^model: *cmu31 (ban-cmu31.pt)" "$work/info.txt" || { cat "$work/info.txt"; exit 1; }  # picked without LibTorch
"$BAN_CLI" convert "$clip" --asf "$asf" -o "$work/clip.csv" >/dev/null
"$BAN_CLI" corrupt "$work/clip.csv" --protocol long-gap:0.5:lwrist --seed 3 -o "$work/damaged.csv" >/dev/null
for method in spline linear sr-l1 pca lrmc; do
  "$BAN_CLI" recover "$work/damaged.csv" --method "$method" -o "$work/$method.csv" >/dev/null
done
# --no-model: the default's classical members, with no network to load (a CMU clip the shipped model fits).
"$BAN_CLI" recover "$work/damaged.csv" --no-model -o "$work/classical.csv" >"$work/classical.txt"
grep -q "with the classical ensemble (no model, as asked" "$work/classical.txt" || { cat "$work/classical.txt"; exit 1; }
"$BAN_CLI" models >"$work/models.txt"  # to a file: grep -q stops reading early (SIGPIPE under pipefail)
grep -q "^ban-cmu31.pt" "$work/models.txt"
grep -q "licence:   CMU" "$work/models.txt"
grep -q "^ban-bn22.pt" "$work/models.txt"
grep -q "licence:   CC BY-NC 4.0" "$work/models.txt"
grep -q "^markers/ban-opencap51.pt" "$work/models.txt"  # the marker model
"$BAN_CLI" score "$work/clip.csv" "$work/spline.csv" --mask "$work/damaged.csv" | grep -q -i rmse
if "$BAN_CLI" recover "$work/damaged.csv" --method ban -o "$work/ban.csv" 2>"$work/err"; then
  echo "recover --method ban ran without its backend"; exit 1
fi
grep -q "no-backend.so" "$work/err" || { cat "$work/err"; exit 1; }
[[ ! -e "$work/ban.csv" ]] || { echo "partial output left behind"; exit 1; }
if "$BAN_CLI" doctor 2>"$work/err"; then echo "doctor ran without its module"; exit 1; fi
grep -q "no-module.so" "$work/err" || { cat "$work/err"; exit 1; }
echo "core commands ran without LibTorch; network commands name what they could not load"
