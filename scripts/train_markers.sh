#!/usr/bin/env bash
# Trains the OpenCap 51-marker BAN model (issue 13's learned marker model) on
# scripts/marker_split.py's split: subjects A, B and D train, E validates, C and F are held out.
# The recipe of the CMU and Bandai Namco models where it applies (rotations, one learning-rate
# schedule: minutes on one core 40 + 20 + 10 at lr 1e-3, 3e-4, 1e-4), at 50 fps so that a
# 128-frame window spans 2.56 s (the longest evaluated gap is 2 s), without mirroring (the set has
# right-only markers such as r_thigh5, which a mirror would put on the wrong leg). Every stage
# checkpoints and resumes: run the script again after an interruption and it continues.
#
#   scripts/train_markers.sh WORK_DIR [BAN]      (BAN: the ban executable; default build/bin/ban)
#
# Writes WORK_DIR/split, WORK_DIR/ban-opencap51.pt and WORK_DIR/prior/ban-opencap51.pt (the shipped
# model) with their JSONL logs.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
work=${1:?usage: train_markers.sh WORK_DIR [BAN]}
ban=${2:-$root/build/bin/ban}
mkdir -p "$work"
[[ -f "$work/split/train/manifest.tsv" ]] || "$root/scripts/marker_split.py" "$work/split"

source "$root/scripts/train_stage.sh"
stage() { train_stage "$ban" "$work/split/train" "$@"; }  # stage OUT N LR MINUTES ARGS...
out=$work/ban-opencap51.pt
args=(--architecture ban --preset cpu --fps 50 --window 128 --stride 8 --no-mirror --rotate 0.3)
stage "$out" 1 1e-3 40 "${args[@]}"
stage "$out" 2 3e-4 20 "${args[@]}"
stage "$out" 3 1e-4 10 "${args[@]}"
# Session 20: the pose prior's channels added to that model (new weights and the output layer at 0,
# so training starts from the prior's own fill), then 20 min at 1e-4 and 20 at 3e-5. The model of
# this stage is the shipped one (in its own folder: the file name is the set's tag).
prior=$work/prior/ban-opencap51.pt
mkdir -p "$work/prior"
stage "$prior" 4 1e-4 20 --init "$out" --pose-prior "${args[@]}"
stage "$prior" 5 3e-5 20 --pose-prior "${args[@]}"
echo "model: $prior (before the pose prior: $out)"
