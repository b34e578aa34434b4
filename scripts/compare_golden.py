#!/usr/bin/env python3
"""Compares two golden output folders (scripts/golden.sh): every CSV must have the same header
and agree to 1e-6 in every cell (empty cells must be empty in both). Exit 1 on any difference."""
import math, os, sys

def cells(path):
    with open(path) as f:
        return [line.rstrip("\n").split(",") for line in f]

def compare(a, b, tol=1e-6):
    ra, rb = cells(a), cells(b)
    if len(ra) != len(rb):
        return f"{len(ra)} against {len(rb)} lines", None
    worst, identical = 0.0, True
    for n, (x, y) in enumerate(zip(ra, rb), 1):
        if len(x) != len(y):
            return f"line {n}: {len(x)} against {len(y)} cells", None
        for u, v in zip(x, y):
            if u == v:
                continue
            identical = False
            try:
                d = abs(float(u) - float(v))
            except ValueError:
                return f"line {n}: '{u}' against '{v}'", None
            if not d <= tol:
                return f"line {n}: {u} against {v} (difference {d:g})", None
            worst = max(worst, d)
    return None, ("bit for bit" if identical else f"within {worst:.2g}")

def main():
    a, b = sys.argv[1], sys.argv[2]
    names = sorted(f for f in os.listdir(a) if f.endswith(".csv"))
    missing = [f for f in names if not os.path.exists(os.path.join(b, f))]
    bad = 0
    for f in names:
        if f in missing:
            print(f"MISSING {f}"); bad += 1; continue
        err, how = compare(os.path.join(a, f), os.path.join(b, f))
        print(f"{'DIFF ' + err if err else how:<40} {f}")
        bad += err is not None
    print(f"{len(names) - bad}/{len(names)} agree to 1e-6")
    sys.exit(1 if bad else 0)

main()
