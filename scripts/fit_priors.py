#!/usr/bin/env python3
"""Fitted priors (expected RMSE = a + b * gap seconds + c * seconds², in metres) for the ensemble's members
from a scripts/marker_table.py run: the pooled RMSE of each method at each one-marker gap length.

    scripts/fit_priors.py TABLE_DIR        (TABLE_DIR/results.json from marker_table.py --set=fit)

Prints one line per method: a, b and the pooled RMSE (mm) it was fitted to, and the fit's values
there. a is searched in 0.1 mm .. 10 cm, b in 0 .. 0.2 m/s and c in 0 .. 0.15 m/s² (the ensemble refuses priors that
fall with the gap's length).
"""
import json, math, sys
from pathlib import Path


def fit(xs, ys):
    """a, b, c minimising the squared log error of a + b x + c x² against ys: the ensemble mixes
    priors with probe errors geometrically, so relative misfit is what matters (a straight
    least-squares line through LRMC's or the spline's convex curve would put their short-gap error
    ten times too high)."""
    best = None
    for i in range(101):
        a = 1e-4 * (1000.0 ** (i / 100.0))  # 0.1 mm .. 10 cm
        for j in range(101):
            b = 0.2 * j / 100.0
            for k in range(61):
                c = 0.15 * k / 60.0
                err = sum((math.log(a + b * x + c * x * x) - math.log(y)) ** 2 for x, y in zip(xs, ys))
                if best is None or err < best[0]:
                    best = (err, a, b, c)
    return best[1:]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    rows = json.loads((Path(sys.argv[1]) / "results.json").read_text())
    methods = list(dict.fromkeys(r["method"] for r in rows))
    lengths = sorted({float(r["protocol"].split(":")[1]) for r in rows if r["protocol"].startswith("long-gap:")})
    for m in methods:
        xs, ys = [], []
        for s in lengths:
            cells = [r for r in rows if r["method"] == m and r["protocol"] == f"long-gap:{s:g}" and r["entries"] > 0]
            n = sum(r["entries"] for r in cells)
            if n:
                xs.append(s)
                ys.append((sum(r["rmse_mm"] ** 2 * r["entries"] for r in cells) / n) ** 0.5 / 1000.0)
        a, b, c = fit(xs, ys)
        print(f"{m:12s} a {a:.4f} m  b {b:.4f} m/s  c {c:.4f} m/s²   pooled mm (fit): " +
              " ".join(f"{x:g}s {1000 * y:.1f} ({1000 * (a + b * x + c * x * x):.1f})" for x, y in zip(xs, ys)))


if __name__ == "__main__":
    main()
