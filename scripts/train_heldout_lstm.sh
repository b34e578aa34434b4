#!/usr/bin/env bash
# Trains the masked-BiLSTM member of the default fill on the held-out-subject split (CMU subjects
# 02 and 49 never seen) plus the extra CMU takes (manifest-extra.tsv, subjects 02/49 dropped),
# with rotation augmentation (upside down too) and extremity-weighted one-joint gaps, and the
# same learning-rate schedule as BAN (1e-3, then 3e-4, then 1e-4; each stage resumes the last).
#
#   scripts/train_heldout_lstm.sh OUT.pt [MINUTES_AT_1e-3 MINUTES_AT_3e-4 MINUTES_AT_1e-4]
#
# Resumable: run it again and each stage continues from OUT.pt.train (a finished stage is
# skipped by its marker file OUT.pt.stageN).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:?usage: train_heldout_lstm.sh OUT.pt [M1 M2 M3]}
m1=${2:-60} m2=${3:-25} m3=${4:-15}
data=${BAN_DATA_DIR:-$root/../shared/data}
ban=${BAN_CLI:-$root/build/examples/ban}
split=${BAN_SPLIT_DIR:-/tmp/ban-heldout}
BAN_DATA_DIR=$data "$root/scripts/heldout_split.sh" "$split" 02 49 >/dev/null
mkdir -p "$split/train-x"
cmu=$(cd "$data/cmu" && pwd)
{
  cat "$split/train/manifest.tsv"
  # Extra takes: absolute paths; subjects 02 and 49 are held out.
  awk -F'\t' -v OFS='\t' -v root="$cmu" 'FNR == 1 { next } $9 == "02" || $9 == "49" { next }
    { $1 = root "/" $1; $10 = root "/" $10; print }' "$cmu/manifest-extra.tsv"
} > "$split/train-x/manifest.tsv"
common=(--data "$split/train-x" --out "$out" --architecture lstm --preset cpu --hidden 192
        --rotate 0.3 --extremity-share 0.5 --log "$out.log.jsonl")
stage() {  # stage N LR MINUTES [--resume]
  local n=$1 lr=$2 minutes=$3; shift 3
  [[ -e "$out.stage$n" ]] && return 0
  "$ban" train "${common[@]}" --lr "$lr" --max-minutes "$minutes" "$@"
  touch "$out.stage$n"
}
if [[ -e "$out.train" ]]; then stage 1 1e-3 "$m1" --resume; else stage 1 1e-3 "$m1"; fi
stage 2 3e-4 "$m2" --resume
stage 3 1e-4 "$m3" --resume
