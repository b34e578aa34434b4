#!/usr/bin/env bash
# Reproduces the shipped Bandai Namco model set and its held-out table from a fresh clone:
# splits the clips (scripts/bandai_split.sh: styles "giant" and "tired", contents "dance-short"
# and "kick" held out), trains the BAN and masked-BiLSTM members (scripts/train_bandai.sh), builds
# SR-L1's pose dictionary of the training clips, and evaluates every method on the held-out clips
# (docs/results/bandai). Each training stage checkpoints and resumes: run the script again after an
# interruption and it continues.
#
#   scripts/reproduce_bandai.sh WORK_DIR        (models and results under WORK_DIR)
#
# Wall time as shipped: about 6.2 h on 2 cores (BAN 140 min and, with the pose prior, 70 more;
# LSTM 144 min; evaluation 5 min).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
work=${1:?usage: reproduce_bandai.sh WORK_DIR}
mkdir -p "$work"
export BAN_DATA_DIR=${BAN_DATA_DIR:-$root/../shared/data}
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
ban=$root/build/bin/ban
"$root/scripts/train_bandai.sh" "$work" "$ban"
set_dir=$work/prior  # the shipped BAN (train_bandai.sh's last stages) and its set's files beside it
[[ -e "$set_dir/sr-l1-bn22.json" ]] || "$ban" dictionary --data "$work/split/test" --out "$set_dir/sr-l1-bn22.json"
# The set's card (its licence, and clip_fills: the clip's own SR-L1, PCA and LRMC join the members).
cp "$root/models/ban-bn22.card.json" "$set_dir/ban-bn22.card.json"
mkdir -p "$set_dir/baselines"
cp "$work/lstm-bn22.pt" "$set_dir/baselines/lstm-bn22.pt"
time "$ban" eval --data "$work/split/test" --split val --repeats 2 \
  --protocols long-gap,extremity,random:0.2,random:0.4,long-random:0.2,long-random:0.4 \
  --methods ensemble,auto,ban,lstm,sr-l1,lrmc,pca,rigid-body,pattern,spline,linear \
  --model "$set_dir/ban-bn22.pt" --baselines "$set_dir/baselines" --out "$work/heldout"
echo "results: $work/heldout/results.md"
