#!/usr/bin/env bash
# Reproduces the shipped default fill and its held-out table from a fresh clone: splits the CMU
# data by subject (02 and 49 held out, the extra takes included), trains the masked-BiLSTM baseline,
# fine-tunes BAN, builds SR-L1's pose dictionary, and evaluates every method on the
# held-out subjects (docs/results/heldout). Each training stage checkpoints and resumes: run the
# script again after an interruption and it continues (a finished stage leaves OUT.stageN).
#
#   scripts/reproduce_heldout.sh WORK_DIR        (models and results under WORK_DIR)
#
# Budget (minutes, one core, as shipped): LSTM 55 + 25 + 15 at lr 1e-3, 3e-4, 1e-4; BAN fine-tuned
# from its base run's weights (models/training/ban-cmu31-base.pt, trained on the same split without
# the extra takes: docs/model-card.md) for 45 + 30 + 35 + 75 + 60 at 3e-4, 1e-4, 1e-4, 1e-4, 3e-5,
# with the LSTM's augmentation, then 25 + 55 at 1e-4, 3e-5 with the pose prior (--init --pose-prior). About
# 7.1 h of training in all, then 20 min of evaluation, on a 2-core machine.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
work=${1:?usage: reproduce_heldout.sh WORK_DIR}
mkdir -p "$work"
export BAN_DATA_DIR=${BAN_DATA_DIR:-$root/../shared/data}
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
ban=$root/build/bin/ban
BAN_MANIFESTS="manifest.tsv manifest-extra.tsv" "$root/scripts/heldout_split.sh" "$work/split" 02 49

source "$root/scripts/train_stage.sh"
stage() { train_stage "$ban" "$work/split/train" "$@"; }  # stage OUT N LR MINUTES ARGS...
aug=(--rotate 0.3 --extremity-share 0.5)
lstm=$work/lstm-cmu31.pt
stage "$lstm" 1 1e-3 55 --architecture lstm --preset cpu --hidden 192 "${aug[@]}"
stage "$lstm" 2 3e-4 25 --architecture lstm --preset cpu --hidden 192 "${aug[@]}"
stage "$lstm" 3 1e-4 15 --architecture lstm --preset cpu --hidden 192 "${aug[@]}"
banm=$work/ban-cmu31.pt
stage "$banm" 1 3e-4 45 --init "$root/models/training/ban-cmu31-base.pt" "${aug[@]}"
stage "$banm" 2 1e-4 30 "${aug[@]}"
stage "$banm" 3 1e-4 35 "${aug[@]}"
stage "$banm" 4 1e-4 75 "${aug[@]}"
stage "$banm" 5 3e-5 60 "${aug[@]}"
# Session 19: the pose prior's channels added to that model (new weights and the output layer at 0),
# trained on at 1e-4 for 25 min, then at 3e-5 for 55.
banp=$work/ban-cmu31-prior.pt
stage "$banp" 6 1e-4 25 --init "$banm" --pose-prior "${aug[@]}"
stage "$banp" 7 3e-5 55 --pose-prior "${aug[@]}"
# The shipped card beside it: its "ban_prior" (the BAN member's expected error in the default) is
# part of the shipped default; without a card the member gets the built-in 0.034 m + 0.023 m/s.
cp "$root/models/ban-cmu31.card.json" "$work/ban-cmu31-prior.card.json"
[[ -e "$work/sr-l1-cmu31.json" ]] || "$ban" dictionary --data "$work/split/test" --out "$work/sr-l1-cmu31.json"
mkdir -p "$work/baselines"
cp "$lstm" "$work/baselines/lstm-cmu31.pt"
cp "$root/models/baselines/fcnn-cmu31.pt" "$work/baselines/fcnn-cmu31.pt"
cp "$work/sr-l1-cmu31.json" "$work/baselines/sr-l1-cmu31.json"
time "$ban" eval --data "$work/split/test" --split val --repeats 2 \
  --protocols long-gap,extremity,random:0.2,random:0.4,long-random:0.2,long-random:0.4 \
  --methods ensemble,auto,ban,lstm,sr-l1,lrmc,pca,rigid-body,pattern,spline,linear --model "$banp" --baselines "$work/baselines" \
  --out "$work/heldout"
echo "results: $work/heldout/results.md"
