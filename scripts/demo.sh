#!/usr/bin/env bash
# The main job, on a fresh Debian 12 machine: installs dependencies, builds, takes a real CMU
# clip, damages it with the paper's protocols, recovers it with the default fill (BAN, the LSTM, SR-L1 and interpolation, weighted per gap), BAN alone, spline and linear, and
# prints RMSE and bone-length error for BAN, linear and spline side by side; writes an SVG (and
# PNG) strip of skeleton poses: ground truth, damaged, and each recovery with the recovered
# joints in green (like the paper's Fig. 3).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh" >/dev/null
ban="${BAN_BUILD_DIR:-$root/build}/bin/ban"
out=${BAN_DEMO_OUT:-$root/out/demo}
mkdir -p "$out"

# The clip: $BAN_DEMO_CLIP, else CMU 02_05 (boxing) from $BAN_DATA_DIR (default ../shared/data),
# else that take fetched from the CMU site (needs internet; untested on the build machine).
# Subject 02 is held out: the shipped model was trained without any clip of subjects 02 and 49
# (docs/model-card.md), so these numbers are for a person and a clip it never saw.
data=${BAN_DATA_DIR:-$root/../shared/data}
clip=${BAN_DEMO_CLIP:-$data/cmu/boxing/02_05.amc}
asf_opt=()
if [[ ! -f "$clip" ]]; then
  echo "demo: no clip at $clip; fetching CMU take 02_05 (set BAN_DATA_DIR to use local data)"
  mkdir -p "$out/cmu"
  curl -fsSL -o "$out/cmu/02.asf" "http://mocap.cs.cmu.edu/subjects/02/02.asf"
  curl -fsSL -o "$out/cmu/02_05.amc" "http://mocap.cs.cmu.edu/subjects/02/02_05.amc"
  clip="$out/cmu/02_05.amc"
  asf_opt=(--asf "$out/cmu/02.asf")
fi

echo "== clip: $clip (the shipped model never saw this subject unless BAN_DEMO_CLIP says otherwise)"
"$ban" info "$clip" "${asf_opt[@]}" | sed -n 2,4p
"$ban" convert "$clip" "${asf_opt[@]}" --units cm -o "$out/truth.csv" >/dev/null

names=()
for protocol in "long-gap --seconds 0.5" "long-gap --seconds 1.0" "long-gap --seconds 1.5" "long-gap --seconds 2.0" "random --ratio 0.4"; do
  name=$(echo "$protocol" | sed -e 's/long-gap --seconds /gap-/' -e 's/random --ratio /random-/')
  names+=("$name")
  "$ban" corrupt "$out/truth.csv" --protocol $protocol --seed 7 -o "$out/damaged-$name.csv" >/dev/null
  for method in ensemble ban spline linear; do
    "$ban" recover "$out/damaged-$name.csv" --method "$method" -o "$out/$method-$name.csv" >/dev/null
    "$ban" score "$out/truth.csv" "$out/$method-$name.csv" --mask "$out/damaged-$name.csv" --json > "$out/score-$method-$name.json"
  done
done
# One table: RMSE per method (the default ensemble, BAN alone, spline, linear), and how many times
# lower the default's RMSE is than the better of the two interpolations (awk: no Python needed).
value() {  # value FILE KEY: a number from ban score's flat JSON
  sed -n "s/.*\"$2\":\([-0-9.eE+]*\).*/\1/p" "$1"
}
printf '\n%-11s %35s  %s\n' "" "RMSE cm" "the default against the better"
printf '%-11s %8s %8s %8s %8s  %s\n' damage default BAN spline linear "interpolation"
for name in "${names[@]}"; do
  row=()
  for method in ensemble ban spline linear; do row+=("$(value "$out/score-$method-$name.json" rmse)"); done
  awk -v n="$name" -v re="${row[0]}" -v rb="${row[1]}" -v rs="${row[2]}" -v rl="${row[3]}" 'BEGIN {
    best = (rs < rl) ? rs : rl
    if (re < best) verdict = sprintf("%.1fx lower (%.2f cm less)", best / re, best - re)
    else verdict = sprintf("HIGHER by %.2f cm", re - best)
    printf "%-11s %8.2f %8.2f %8.2f %8.2f  %s\n", n, re, rb, rs, rl, verdict
  }'
done

"$ban" strip "$out/truth.csv" "$out/damaged-gap-1.0.csv" --row "default=$out/ensemble-gap-1.0.csv" --row "BAN=$out/ban-gap-1.0.csv" \
  --row "spline=$out/spline-gap-1.0.csv" --row "linear=$out/linear-gap-1.0.csv" \
  --title "one joint missing for 1 s: recovered joints in green" -o "$out/strip-gap-1.0.svg"
"$ban" strip "$out/truth.csv" "$out/damaged-random-0.4.csv" --row "default=$out/ensemble-random-0.4.csv" --row "BAN=$out/ban-random-0.4.csv" \
  --row "spline=$out/spline-random-0.4.csv" --title "40 % of joints missing in gaps" -o "$out/strip-random-0.4.svg"
echo
echo "files in $out"
