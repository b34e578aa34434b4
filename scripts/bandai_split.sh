#!/usr/bin/env bash
# Manifests for the Bandai Namco Research Motiondataset-1 (BVH, 22 joints, 30 fps, cm), with
# held-out styles and contents, for training and evaluating a model on that skeleton.
#
#   scripts/bandai_split.sh OUT_DIR
#
# Held out (never trained on, never used to choose a model): every clip of the styles "giant"
# and "tired" (unusual and slow motion) and of the contents "dance-short" and "kick" (motions no
# training clip has). Validation (model selection): the style "proud". Training: the rest.
# Writes OUT_DIR/train/manifest.tsv (train + val: for `ban train`) and OUT_DIR/test/manifest.tsv
# (the held-out clips as "val", the training clips as "train" for methods that need training
# poses: `ban eval --data OUT_DIR/test --split val`). Paths are absolute; the data stays where it
# is (read-only is fine). Activity = the clip's content, subject = its style.
set -euo pipefail
[[ $# -eq 1 ]] || { sed -n 2,13p "$0"; exit 2; }
out=$1
data=${BAN_DATA_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/../shared/data}
src="$data/bandai_namco"
[[ -f "$src/MANIFEST.md" ]] || { echo "bandai_split: no $src/MANIFEST.md (set BAN_DATA_DIR)" >&2; exit 1; }
root=$(cd "$src" && pwd)
mkdir -p "$out/train" "$out/test"
header=$'path\tclip\tactivity\tframes\tfps\tjoints\tsplit\tformat\tsubject\tskeleton\tunit'
for part in train test; do
  {
    echo "$header"
    # MANIFEST.md rows: | dataset-1_<content>_<style>_<n>.bvh | frames | frame time | sha256 |
    awk -F'|' -v root="$root" -v part="$part" -v OFS='\t' '
      $2 ~ /\.bvh/ {
        file = $2; gsub(/ /, "", file); frames = $3; gsub(/ /, "", frames)
        name = file; sub(/\.bvh$/, "", name); sub(/^dataset-1_/, "", name)
        n = split(name, f, "_"); content = f[1]; style = f[2]
        held = (style == "giant" || style == "tired" || content == "dance-short" || content == "kick")
        split_name = (style == "proud") ? "val" : "train"
        if (part == "train" && !held) print root "/" file, name, content, frames, 30, 22, split_name, "bvh", style, "", "cm"
        if (part == "test" && held) print root "/" file, name, content, frames, 30, 22, "val", "bvh", style, "", "cm"
        if (part == "test" && !held && split_name == "train") print root "/" file, name, content, frames, 30, 22, "train", "bvh", style, "", "cm"
      }' "$src/MANIFEST.md"
  } > "$out/$part/manifest.tsv"
done
for part in train test; do
  echo "$out/$part/manifest.tsv: $(awk -F'\t' 'NR > 1 { n[$7]++ } END { printf "%d train, %d val", n["train"], n["val"] }' "$out/$part/manifest.tsv") clips"
done
