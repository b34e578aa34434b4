#!/usr/bin/env bash
# Trains the Bandai Namco 22-joint models (the BAN member and the masked-BiLSTM member of the
# default fill) on scripts/bandai_split.sh's training split, with the same budget and learning-rate
# schedule for both (minutes on one core: 55 + 25 + 15 at lr 1e-3, 3e-4, 1e-4), rotations and
# extremity-weighted gaps, as for the CMU models. Every stage checkpoints and resumes: run the
# script again after an interruption and it continues (a finished stage leaves OUT.stageN).
#
#   scripts/train_bandai.sh WORK_DIR [BAN]      (BAN: the ban executable; default build/bin/ban)
#
# Writes WORK_DIR/split, WORK_DIR/ban-bn22.pt, WORK_DIR/prior/ban-bn22.pt (the shipped BAN) and
# WORK_DIR/lstm-bn22.pt with their JSONL logs.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
work=${1:?usage: train_bandai.sh WORK_DIR [BAN]}
ban=${2:-$root/build/bin/ban}
mkdir -p "$work"
[[ -f "$work/split/train/manifest.tsv" ]] || "$root/scripts/bandai_split.sh" "$work/split"

source "$root/scripts/train_stage.sh"
stage() { train_stage "$ban" "$work/split/train" "$@"; }  # stage OUT N LR MINUTES ARGS...
aug=(--rotate 0.3 --extremity-share 0.5)
for arch in ban lstm; do
  out=$work/$arch-bn22.pt
  extra=(--architecture "$arch" --preset cpu "${aug[@]}")
  [[ $arch == lstm ]] && extra+=(--hidden 192)
  stage "$out" 1 1e-3 55 "${extra[@]}"
  stage "$out" 2 3e-4 25 "${extra[@]}"
  stage "$out" 3 1e-4 15 "${extra[@]}"
  # BAN's second anneal (session 12): the LSTM's first stage ran 104 min at 1e-3 (docs/model-card.md),
  # so BAN gets 45 min more, to about the LSTM's 144.
  if [[ $arch == ban ]]; then
    stage "$out" 4 3e-4 30 "${extra[@]}"
    stage "$out" 5 1e-4 15 "${extra[@]}"
  fi
done
# Session 20: the pose prior's channels added to the BAN (new weights and the output layer at 0, so
# training starts from the prior's own fill), then 25 min at 1e-4 and 45 at 3e-5, as for CMU. The
# model of this stage is the shipped one (in its own folder: the file name is the set's tag).
prior=$work/prior/ban-bn22.pt
mkdir -p "$work/prior"
stage "$prior" 6 1e-4 25 --init "$work/ban-bn22.pt" --pose-prior "${aug[@]}"
stage "$prior" 7 3e-5 45 --pose-prior "${aug[@]}"
echo "models: $prior $work/lstm-bn22.pt (BAN before the pose prior: $work/ban-bn22.pt)"
