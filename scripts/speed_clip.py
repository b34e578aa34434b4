#!/usr/bin/env python3
"""Make the speed benchmark's clips from a CSV of CMU 05_18 (issue 11, docs/recovery.md "Speed").

  build/bin/ban convert $BAN_DATA_DIR/cmu/dancing/05_18.amc --asf $BAN_DATA_DIR/cmu/asf/05.asf -o /tmp/0518.csv
  python3 scripts/speed_clip.py /tmp/0518.csv /tmp/clean30.csv /tmp/long30.csv [--seed 1]

clean30.csv: every 4th frame of the take (120 -> 30 fps), tiled to 10,000 frames, nothing missing.
long30.csv: the same with 12 of the 31 joints missing in each 60-frame block (chosen with
random.Random(seed)), so 40 % of the samples are gaps. The clip data stays outside the repository.
"""
import argparse
import random
import sys

FRAMES, BLOCK, MISSING = 10000, 60, 12


def read(path):
    comments, header, rows = [], None, []
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if not line.strip():
                continue
            if line.startswith("#"):
                if not line.startswith("# fps="):
                    comments.append(line)
                continue
            if header is None:
                header = line.split(",")
            else:
                rows.append(line.split(","))
    if header is None or not rows:
        sys.exit(f"{path}: no header or no frames")
    return comments, header, rows


def write(path, comments, header, rows):
    with open(path, "w") as f:
        f.write("# fps=30\n")
        for c in comments:
            f.write(c + "\n")
        f.write(",".join(header) + "\n")
        for i, r in enumerate(rows):
            f.write(",".join([str(i)] + r[1:]) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("source")
    ap.add_argument("clean")
    ap.add_argument("damaged")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    comments, header, rows = read(a.source)
    rows = rows[::4]
    rows = [rows[i % len(rows)] for i in range(FRAMES)]
    write(a.clean, comments, header, rows)
    joints = (len(header) - 1) // 3
    rng = random.Random(a.seed)
    damaged = []
    for b in range(0, FRAMES, BLOCK):
        gone = set(rng.sample(range(joints), MISSING))
        for r in rows[b:b + BLOCK]:
            r = list(r)
            for j in gone:
                r[1 + 3 * j:4 + 3 * j] = ["", "", ""]
            damaged.append(r)
    write(a.damaged, comments, header, damaged)


if __name__ == "__main__":
    main()
