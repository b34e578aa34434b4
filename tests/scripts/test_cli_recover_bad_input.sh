#!/usr/bin/env bash
# `ban recover` on bad input of every kind: a non-zero exit, a one-line message naming the file
# (and the line, for malformed text), and no output file at all: no temp file either, and an
# output that existed before is left byte for byte and inode for inode as it was. A good run
# replaces the output by a rename (a new inode) and leaves no temp file.
set -euo pipefail
: "${BAN_CLI:?}" "${BAN_DATA_DIR:?}" "${BAN_BINARY_DIR:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ban() { "$BAN_CLI" "$@"; }
fail() { echo "FAIL: $*"; exit 1; }

# A small untrained model for the 31 CMU joints (as the make_test_model fixture writes it).
"$BAN_BINARY_DIR/tests/make_test_model" "$work/model.pt"
ban convert "$BAN_DATA_DIR/cmu/running/09_01.amc" --units cm -o "$work/truth.csv" >/dev/null
ban corrupt "$work/truth.csv" --protocol random:0.3 --seed 3 -o "$work/damaged.csv" >/dev/null
grep -q '^# fps=120$' "$work/damaged.csv" || fail "damaged clip has no '# fps=120' comment"
header_line=$(grep -n '^frame,' "$work/damaged.csv" | cut -d: -f1)
d1=$((header_line + 1))  # line of the first data row

# ---- bad inputs ------------------------------------------------------------------------------
bad="$work/bad"
mkdir "$bad"
: > "$bad/empty.csv"
head -n "$header_line" "$work/damaged.csv" > "$bad/header_only.csv"
awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { for (i = 2; i <= NF; ++i) $i = "" } { print }' "$work/damaged.csv" > "$bad/all_missing.csv"
sed "${header_line}s/lhumerus_/lhumerusX_/g; ${header_line}s/rfoot_/rheel_/g" "$work/damaged.csv" > "$bad/unknown_joints.csv"
sed "${header_line}s/\([a-z]*\)_\([xyz]\)/other\1_\2/g" "$work/damaged.csv" > "$bad/no_known_joint.csv"
grep -v '^# fps=' "$work/damaged.csv" > "$bad/no_fps.csv"
# line d1+3, cell 2 set to "$1" (cells 3, 4 of the same joint keep their values)
cell() { awk -F, -v L=$((d1 + 3)) -v v="$1" 'BEGIN { OFS = "," } NR == L { $2 = v; $3 = ($3 == "" ? 1 : $3); $4 = ($4 == "" ? 1 : $4) } { print }' "$work/damaged.csv"; }
cell inf > "$bad/inf.csv"
cell -Infinity > "$bad/minus_infinity.csv"
cell 1e999 > "$bad/overflow.csv"
cell nan > "$bad/one_nan_of_three.csv"
cell 1.5x > "$bad/not_a_number.csv"
awk -F, -v L=$((d1 + 5)) 'BEGIN { OFS = "," } NR == L { NF = NF - 1 } { print }' "$work/damaged.csv" > "$bad/short_row.csv"
awk -v L=$((d1 + 6)) 'NR == L { $0 = $0 ",7" } { print }' "$work/damaged.csv" > "$bad/long_row.csv"
# cut in the middle of a row (a cut inside its last cell would be a valid, shorter clip)
cut=$(awk -v L=$((d1 + 10)) 'NR < L { n += length($0) + 1 } NR == L { print n + int(length($0) / 2); exit }' "$work/damaged.csv")
head -c "$cut" "$work/damaged.csv" > "$bad/truncated.csv"
printf 'clip_joint model_joint extra\n' > "$work/bad_map.txt"
head -c 3000 "$work/model.pt" > "$work/truncated_model.pt"
[[ $(awk -F, -v L=$((d1 + 5)) 'NR == L { print NF }' "$bad/short_row.csv") -lt $(awk -F, -v L=$d1 'NR == L { print NF }' "$bad/short_row.csv") ]] ||
  fail "short_row.csv was not made shorter"

out="$work/out"
mkdir "$out"
printf 'precious,1\n' > "$work/precious"

# expect_fail "WHAT THE MESSAGE SAYS" ARGS...: the recover must fail cleanly. Calls alternate
# between no output file (none may appear, nor anything else in its folder) and an existing one
# (it must keep its bytes and inode). The output is $out/r.csv. (Each call starts LibTorch, ~1-2 s,
# so every bad kind runs once, and twice, with ban and linear, where the filler matters.)
calls=0
expect_fail() {
  local want="$1"
  shift
  local mode err rc inode_before
  mode=$([[ $((calls++ % 2)) == 0 ]] && echo absent || echo existing)
  rm -rf "$out" && mkdir "$out"
  if [[ $mode == existing ]]; then cp "$work/precious" "$out/r.csv"; fi
  inode_before=$(stat -c %i "$out/r.csv" 2>/dev/null || echo none)
  set +e
  err=$(ban recover "$@" -o "$out/r.csv" 2>&1 >/dev/null)
  rc=$?
  set -e
  [[ $rc -ne 0 ]] || fail "recover $* ($mode output): exit 0"
  [[ $rc -le 2 ]] || fail "recover $* ($mode output): exit $rc (an unexpected error, not a ban::Error): $err"
  [[ $(printf '%s\n' "$err" | wc -l) -eq 1 && "$err" == "ban: "* ]] || fail "recover $*: not a one-line error: $err"
  [[ "$err" == *"$want"* ]] || fail "recover $*: expected '$want' in: $err"
  if [[ $mode == absent ]]; then
    [[ -z $(ls -A "$out") ]] || fail "recover $*: left files behind: $(ls -A "$out")"
  else
    [[ $(ls -A "$out") == r.csv ]] || fail "recover $*: left files behind: $(ls -A "$out")"
    cmp -s "$work/precious" "$out/r.csv" || fail "recover $*: changed the existing output"
    [[ $(stat -c %i "$out/r.csv") == "$inode_before" ]] || fail "recover $*: replaced the existing output"
  fi
  echo "refused ($mode output): $err"
}

model=(--model "$work/model.pt" --method ban)
# Malformed text: refused while reading, before any filler runs.
expect_fail "$bad/empty.csv:1: empty CSV file" "$bad/empty.csv" "${model[@]}"
expect_fail "$bad/header_only.csv:$header_line: CSV file has no data rows" "$bad/header_only.csv" "${model[@]}"
expect_fail "$bad/inf.csv:$((d1 + 3)): column 2 is infinite" "$bad/inf.csv" "${model[@]}"
expect_fail "$bad/minus_infinity.csv:$((d1 + 3)): column 2 is infinite" "$bad/minus_infinity.csv" --method linear
expect_fail "$bad/overflow.csv:$((d1 + 3)): column 2 is not a number" "$bad/overflow.csv" "${model[@]}"
expect_fail "$bad/not_a_number.csv:$((d1 + 3)): column 2 is not a number" "$bad/not_a_number.csv" --method spline
expect_fail "$bad/one_nan_of_three.csv:$((d1 + 3)): joint 'root' has only 2 of its 3 values" "$bad/one_nan_of_three.csv" "${model[@]}"
expect_fail "$bad/short_row.csv:$((d1 + 5)): row has" "$bad/short_row.csv" "${model[@]}"
expect_fail "$bad/long_row.csv:$((d1 + 6)): row has" "$bad/long_row.csv" --method linear
expect_fail "$bad/truncated.csv:$((d1 + 10)): row has" "$bad/truncated.csv" "${model[@]}"
expect_fail "$work/nonexistent.csv: cannot open" "$work/nonexistent.csv" "${model[@]}"
# Checked by the command, for every filler.
for m in "--model=$work/model.pt" "--method=ban" "--method=linear"; do
  expect_fail "$bad/all_missing.csv: every cell is missing" "$bad/all_missing.csv" "$m"
  expect_fail "$bad/no_fps.csv: no frame rate" "$bad/no_fps.csv" "$m"
  expect_fail "$work/damaged.csv: --fps must be a positive number, got 0" "$work/damaged.csv" --fps 0 "$m"
  expect_fail "$work/damaged.csv: --fps must be a positive number, got -30" "$work/damaged.csv" --fps=-30 "$m"
  expect_fail "$work/damaged.csv: --fps must be a positive number, got nan" "$work/damaged.csv" --fps nan "$m"
done
# Joints and models: only the learned filler knows the model's joints.
expect_fail "$bad/unknown_joints.csv: the clip's joints do not match the model's; unknown to the model: rheel, lhumerusX; missing from the clip: rfoot, lhumerus" \
  "$bad/unknown_joints.csv" "${model[@]}"
expect_fail "$bad/no_known_joint.csv: nothing to recover from: no joint the model knows is observed" \
  "$bad/no_known_joint.csv" "${model[@]}" --allow-unmatched-joints
expect_fail "$work/bad_map.txt:1: expected 'clip_name model_name'" "$work/damaged.csv" "${model[@]}" --joint-map "$work/bad_map.txt"
expect_fail "$work/nonexistent.pt: cannot open" "$work/damaged.csv" --model "$work/nonexistent.pt"
expect_fail "$work/truncated_model.pt: model file is corrupt or truncated" "$work/damaged.csv" --model "$work/truncated_model.pt"
expect_fail "--method: unknown method 'nope'" "$work/damaged.csv" --method nope
expect_fail "allow_unmatched_joints works with the network methods only" "$bad/unknown_joints.csv" --allow-unmatched-joints


# An output folder that does not exist: the error names the output; nothing is created.
set +e
err=$(ban recover "$work/damaged.csv" --method linear -o "$work/no/such/dir/r.csv" 2>&1 >/dev/null); rc=$?
set -e
[[ $rc -ne 0 && "$err" == "ban: "*"$work/no/such/dir/r.csv"* ]] || fail "missing output folder: rc=$rc $err"
[[ ! -e "$work/no" ]] || fail "missing output folder: something was created"
echo "refused: output in a missing folder -> $err"
# An output that is a folder.
mkdir "$work/a_dir"
set +e
err=$(ban recover "$work/damaged.csv" --method linear -o "$work/a_dir" 2>&1 >/dev/null); rc=$?
set -e
[[ $rc -ne 0 && "$err" == "ban: "*"$work/a_dir"* && -z $(ls -A "$work/a_dir") ]] || fail "output is a folder: rc=$rc $err"
[[ -z $(find "$work" -mindepth 1 -maxdepth 1 -name '.*tmp*') ]] || fail "output is a folder: left $(find "$work" -mindepth 1 -maxdepth 1 -name '.*tmp*')"
echo "refused: output is a folder -> $err"

# ---- good runs ---------------------------------------------------------------------------------
# An existing output is replaced by a rename (new inode, whole file), and no temp file is left.
# Observed cells are copied through as written; every missing cell is filled.
check_filled() {  # DAMAGED RECOVERED
  awk -F, 'NR == FNR { if ($0 ~ /^[0-9]/) d[FNR] = $0; next }
           /^[0-9]/ { n++; split(d[FNR], a, ","); if (length(d[FNR]) == 0) { print "row " FNR " not in the damaged clip"; bad = 1; exit }
                      for (i = 2; i <= NF; ++i) { if ($i == "") { print "empty cell, line " FNR; bad = 1; exit }
                                                  if (a[i] != "" && tolower(a[i]) !~ /nan/ && a[i] != $i) { print "observed cell changed, line " FNR; bad = 1; exit } } }
           END { if (!bad && n == 0) { print "no rows"; bad = 1 } exit bad }' "$1" "$2"
}
awk -F, -v L=$((d1 + 2)) 'BEGIN { OFS = "," } NR == L { $2 = "nan"; $3 = "NaN"; $4 = "-nan" } { print }' "$work/damaged.csv" > "$work/with_nan.csv"
for method in ensemble ban linear spline; do
  m=(--method "$method")
  [[ $method == ban || $method == ensemble ]] && m+=(--model "$work/model.pt")
  inputs=(damaged)
  [[ $method != spline ]] && inputs+=(with_nan)
  for input in "${inputs[@]}"; do
    rm -rf "$out" && mkdir "$out"
    cp "$work/precious" "$out/r.csv"
    inode_before=$(stat -c %i "$out/r.csv")
    ban recover "$work/$input.csv" "${m[@]}" -o "$out/r.csv" >/dev/null
    [[ $(ls -A "$out") == r.csv ]] || fail "$method $input: left files behind: $(ls -A "$out")"
    [[ $(stat -c %i "$out/r.csv") != "$inode_before" ]] || fail "$method $input: output written in place, not renamed"
    check_filled "$work/$input.csv" "$out/r.csv" || fail "$method $input: bad output"
    [[ $(grep -c '^[0-9]' "$out/r.csv") == $(grep -c '^[0-9]' "$work/$input.csv") ]] || fail "$method $input: frame count"
  done
  echo "recovered with $method: complete output, atomically replaced"
done
# With the explicit flag, unknown joints are interpolated and reported.
rm -rf "$out" && mkdir "$out"
msg=$(ban recover "$bad/unknown_joints.csv" "${model[@]}" --allow-unmatched-joints -o "$out/r.csv")
[[ "$msg" == *"interpolated (unknown to the model): rheel, lhumerusX"* ]] || fail "unmatched joints: $msg"
check_filled "$bad/unknown_joints.csv" "$out/r.csv" || fail "unmatched joints: bad output"
# The default on joints the model does not know: the classical ensemble, and it says so.
rm -rf "$out" && mkdir "$out"
msg=$(ban recover "$bad/unknown_joints.csv" --model "$work/model.pt" -o "$out/r.csv")
[[ "$msg" == *"the clip's joints are not the model's, so no network"* ]] || fail "default on unknown joints: $msg"
check_filled "$bad/unknown_joints.csv" "$out/r.csv" || fail "default on unknown joints: bad output"
# The clip's own fps, overridden by --fps, is what the output says.
ban recover "$bad/no_fps.csv" --method linear --fps 60 -o "$out/r60.csv" >/dev/null
grep -q '^# fps=60$' "$out/r60.csv" || fail "--fps 60 not in the output"
echo "ok"
