#!/usr/bin/env bash
# Held-out-subject manifests from the CMU manifest, for checking that a model generalises to
# people it never saw (the val split shares subjects with train).
#
#   scripts/heldout_split.sh OUT_DIR SUBJECT...      e.g.  scripts/heldout_split.sh /tmp/heldout 02 49
#
# Writes OUT_DIR/train/manifest.tsv (every other subject, their own train/val split: train a
# model on it) and OUT_DIR/test/manifest.tsv (every clip of the held-out subjects as "val", plus
# the other subjects' train clips as "train" for the methods that need training poses, e.g.
# SR-L1's dictionary: evaluate on it with `ban eval --data OUT_DIR/test --split val`).
# Paths in the new manifests are absolute, so the data stays where it is (read-only is fine).
# BAN_MANIFESTS="manifest.tsv manifest-extra.tsv" splits several CMU manifests into the same two
# (default: manifest.tsv alone), so that the extra takes of held-out subjects stay held out.
set -euo pipefail
[[ $# -ge 2 ]] || { sed -n 2,14p "$0"; exit 2; }
out=$1; shift
data=${BAN_DATA_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/../shared/data}
srcs=()
for m in ${BAN_MANIFESTS:-manifest.tsv}; do
  src="$data/cmu/$m"
  [[ -f "$src" ]] || { echo "heldout_split: no manifest at $src (set BAN_DATA_DIR)" >&2; exit 1; }
  srcs+=("$src")
done
root=$(cd "$data/cmu" && pwd)
mkdir -p "$out/train" "$out/test"
held=" $* "
for part in train test; do
  awk -F'\t' -v OFS='\t' -v root="$root" -v held="$held" -v part="$part" '
    FNR == 1 { delete col; for (i = 1; i <= NF; ++i) col[$i] = i; if (NR == 1) print; next }
    {
      $col["path"] = root "/" $col["path"]; $col["skeleton"] = root "/" $col["skeleton"]
      is_held = index(held, " " $col["subject"] " ") > 0
      if (part == "train" && !is_held) print
      if (part == "test" && is_held) { $col["split"] = "val"; print }
      if (part == "test" && !is_held && $col["split"] == "train") print
    }' "${srcs[@]}" > "$out/$part/manifest.tsv"
done
for part in train test; do
  echo "$out/$part/manifest.tsv: $(awk -F'\t' 'NR > 1 { n[$7]++ } END { printf "%d train, %d val", n["train"], n["val"] }' "$out/$part/manifest.tsv") clips"
done
