#!/usr/bin/env bash
# `ban recover`, `ban convert` and `ban info` on marker files (issue 13): the output format
# follows the output extension; a C3D recovered from a C3D is a rewrite of it (same size, same
# header and parameters, only filled samples changed); bad C3D/TRC input gives a message naming
# the file and the byte offset or line, a non-zero exit, and no output file.
set -euo pipefail
: "${BAN_CLI:?}" "${BAN_DATA_DIR:?}" "${BAN_SOURCE_DIR:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ban() { "$BAN_CLI" "$@"; }
fail() { echo "FAIL: $*"; exit 1; }
markers="$BAN_DATA_DIR/markers"
[[ -d "$markers" ]] || fail "no markers/ in $BAN_DATA_DIR"

# ---- recover: C3D in, C3D out is a rewrite ---------------------------------------------------
src="$markers/samples/c3d/c3dorg_sample01__Eb015vi.c3d"  # DEC, integers, analog data, 226 gaps
ban recover "$src" --method linear -o "$work/filled.c3d" >/dev/null
[[ $(stat -c %s "$src") == $(stat -c %s "$work/filled.c3d") ]] || fail "rewrite changed the file size"
cmp -s -n 5120 "$src" "$work/filled.c3d" || fail "rewrite changed the header or parameter section"
info=$(ban info "$work/filled.c3d")
[[ "$info" == *"missing:   0 joint samples"* ]] || fail "recovered C3D still has gaps: $info"
[[ "$info" == *"DEC, integer storage"* ]] || fail "rewrite lost the processor type or storage: $info"
[[ "$info" == *"markers:   26"* ]] || fail "ban info markers: $info"
# Unchanged input, unchanged bytes (a clip without gaps: recover fills nothing).
ban convert "$markers/cmu41/85_02.c3d" -o "$work/same.c3d" >/dev/null
cmp -s "$markers/cmu41/85_02.c3d" "$work/same.c3d" || fail "an unmodified C3D rewrite is not byte identical"
ban convert "$markers/cmu41/85_02.c3d" --no-rewrite -o "$work/new.c3d" >/dev/null
[[ $(ban info "$work/new.c3d") == *"manufacturer 'libban'"* ]] || fail "--no-rewrite did not write a new file"

# ---- recover: TRC in, TRC out; NaN-free output -----------------------------------------------
trc="$markers/samples/trc/opensim__dataWithBlanksForMissingMarkers.trc"
ban recover "$trc" --method spline -o "$work/filled.trc" >/dev/null
[[ $(ban info "$work/filled.trc") == *"missing:   0 joint samples"* ]] || fail "recovered TRC still has gaps"
ban convert "$work/filled.trc" --nan-free -o "$work/nanfree.trc" >/dev/null
if ban convert "$trc" --nan-free -o "$work/gappy.trc" 2>"$work/err"; then fail "--nan-free wrote a TRC with gaps"; fi
grep -q "is missing in frame" "$work/err" || fail "--nan-free message: $(cat "$work/err")"
[[ ! -e "$work/gappy.trc" ]] || fail "--nan-free left an output file"

# ---- recover --method auto: each gap gets one method, named in the report --------------------
ban corrupt "$markers/cmu41/85_02.c3d" --protocol long-gap:0.5 --seed 3 -o "$work/gappy41.c3d" >/dev/null
out=$(ban recover "$work/gappy41.c3d" --method auto --report "$work/auto.json" -o "$work/auto.c3d")
[[ "$out" == *"with auto (classical)"*"each filled by the member with the lowest error on its probes"* ]] \
  || fail "auto summary: $out"
python3 - "$work/auto.json" <<'PY' || fail "auto report"
import json, sys
gaps = json.load(open(sys.argv[1]))["gaps"]
assert gaps and all(g["filled"] for g in gaps), gaps
for g in gaps:
    method, member = g["method"].split(": ")
    assert method == "auto (classical)", g
    weights = dict(w.rsplit(" ", 1) for w in g["weights"].split(", "))
    assert float(weights[member]) == 1.0 and sum(map(float, weights.values())) == 1.0, g
print("auto:", [g["method"] for g in gaps])
PY
[[ $(ban info "$work/auto.c3d") == *"missing:   0 joint samples"* ]] || fail "auto left gaps"

# ---- convert between every format --------------------------------------------------------------
ban convert "$markers/samples/trc/opensim__subject01_walk1.trc" -o "$work/walk.c3d" >/dev/null
ban convert "$work/walk.c3d" -o "$work/walk.trc" >/dev/null
ban convert "$work/walk.trc" -o "$work/walk.csv" >/dev/null
ban convert "$work/walk.csv" -o "$work/walk2.trc" >/dev/null
[[ $(ban info "$work/walk2.trc" | sed -n 2p) == "frames:    151" ]] || fail "TRC -> C3D -> TRC -> CSV -> TRC lost frames"
amc="$BAN_DATA_DIR/cmu/running/09_01.amc"
ban convert "$amc" -o "$work/run.c3d" >/dev/null
ban convert "$amc" -o "$work/run.trc" >/dev/null
[[ $(ban info "$work/run.trc") == *"units:     mm"* ]] || fail "AMC -> TRC is not in mm"
if ban convert "$amc" -o "$work/run.xyz" 2>"$work/err"; then fail "unknown output extension accepted"; fi
grep -q "unknown output file type '.xyz'" "$work/err" || fail "extension message: $(cat "$work/err")"

# ---- bad input: located message, no output ----------------------------------------------------
for f in c3d_truncated_data.c3d c3d_used_disagrees.c3d trc_ragged.trc; do
  in="$BAN_SOURCE_DIR/tests/data/malformed/$f"
  if ban recover "$in" --method linear -o "$work/bad.out.c3d" 2>"$work/err"; then fail "$f: recover succeeded"; fi
  [[ ! -e "$work/bad.out.c3d" ]] || fail "$f: an output file was written"
  case $f in
    *.c3d) grep -q "^ban: $in: at byte [0-9]*: " "$work/err" || fail "$f: message: $(cat "$work/err")" ;;
    *.trc) grep -q "^ban: $in:9: row has" "$work/err" || fail "$f: message: $(cat "$work/err")" ;;
  esac
done
echo "ok"
