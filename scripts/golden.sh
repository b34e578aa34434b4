#!/usr/bin/env bash
# Golden outputs for refactoring: recovers a fixed set of real clips (held-out CMU subjects 02
# and 49 and one BVH) with every method of `ban recover`, on fixed seeded damage, into OUT_DIR.
# Compare two runs with scripts/compare_golden.py A B (agreement to 1e-6; bit for bit reported).
# Usage: scripts/golden.sh OUT_DIR [BAN_BINARY]
set -euo pipefail
out=${1:?usage: golden.sh OUT_DIR [BAN_BINARY]}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
ban=${2:-$root/build/bin/ban}
data=${BAN_DATA_DIR:-$root/../shared/data}
mkdir -p "$out"
clips=(cmu/running/02_03.amc cmu/gymnastics/49_07.amc cmu/extra_walking/02_02.amc)
methods=(ensemble ban lstm fcnn sr-l1 lrmc pca spline linear)
for clip in "${clips[@]}"; do
  name=$(basename "$clip" .amc)
  subject=${name%%_*}
  for protocol in long-gap:1.0:lwrist random:0.4; do
    tag="$name-${protocol//:/_}"
    "$ban" corrupt "$data/$clip" --asf "$data/cmu/asf/$subject.asf" --protocol "$protocol" --seed 7 -o "$out/$tag.damaged.csv" >/dev/null
    for method in "${methods[@]}"; do
      "$ban" recover "$out/$tag.damaged.csv" --method "$method" -o "$out/$tag.$method.csv" >/dev/null
    done
  done
done
echo "golden: $(ls "$out"/*.csv | wc -l) files in $out"
