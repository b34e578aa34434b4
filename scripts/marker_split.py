#!/usr/bin/env python3
"""Held-out-subject manifests for training and testing a marker model on OpenCap's 51-marker set
($BAN_DATA_DIR/markers/opencap51, TRC at 100 Hz; README there).

    scripts/marker_split.py OUT_DIR [--val E] [--test C,F]

Subjects are the folder names' letters (subjA ... subjF). Writes OUT_DIR/train/manifest.tsv (the
training subjects as "train", the --val subjects as "val": train a model on it with
`ban train --data OUT_DIR/train`) and OUT_DIR/test/manifest.tsv (the --test subjects' trials as
"val", the training subjects' as "train", as scripts/heldout_split.sh does for CMU). Static
trials (55 markers: medial knee and ankle markers added) are left out: the dynamic trials share
the 51 labels. Paths are absolute, so the data stays where it is (read-only is fine).
"""
import os, sys
from pathlib import Path

COLUMNS = ["path", "clip", "activity", "frames", "fps", "joints", "split", "format", "subject", "skeleton"]


def activity(trial):
    for prefix, name in (("DJ", "drop-jump"), ("STS", "sit-to-stand"), ("squat", "squats"), ("walking", "walking")):
        if trial.startswith(prefix):
            return name
    return "other"


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    opts = dict(a[2:].split("=", 1) for a in sys.argv[1:] if a.startswith("--") and "=" in a)
    if len(args) != 1:
        sys.exit(__doc__)
    out = Path(args[0])
    val = set(opts.get("val", "E").split(","))
    test = set(opts.get("test", "C,F").split(","))
    data = Path(os.environ.get("BAN_DATA_DIR", Path(__file__).resolve().parent.parent.parent / "shared/data"))
    root = (data / "markers/opencap51").resolve()
    summary = root / "FILES_SUMMARY.tsv"
    if not summary.exists():
        sys.exit(f"marker_split: no {summary} (set BAN_DATA_DIR)")
    lines = summary.read_text().splitlines()
    head = lines[0].split("\t")
    rows = [dict(zip(head, l.split("\t"))) for l in lines[1:] if l.strip()]
    parts = {"train": [], "test": []}
    for r in rows:
        if int(r["n_points"]) != 51:
            continue  # static trials
        folder, trial = r["relative_path"].split("/")
        subject = folder[4]  # subjA_... -> A
        entry = [str(root / r["relative_path"]), f"{subject}_{Path(trial).stem}", activity(trial), r["n_frames"],
                 r["rate_hz"], "51", "", "trc", subject, ""]
        if subject in test:
            parts["test"].append(entry[:6] + ["val"] + entry[7:])
        else:
            split = "val" if subject in val else "train"
            parts["train"].append(entry[:6] + [split] + entry[7:])
            if split == "train":
                parts["test"].append(entry[:6] + ["train"] + entry[7:])
    for part, entries in parts.items():
        (out / part).mkdir(parents=True, exist_ok=True)
        text = "\t".join(COLUMNS) + "\n" + "".join("\t".join(e) + "\n" for e in entries)
        (out / part / "manifest.tsv").write_text(text)
        counts = {s: sum(1 for e in entries if e[6] == s) for s in ("train", "val")}
        print(f"{out / part / 'manifest.tsv'}: {counts['train']} train, {counts['val']} val")


if __name__ == "__main__":
    main()
