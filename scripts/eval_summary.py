#!/usr/bin/env python3
"""Summaries of a `ban eval` results.json, as Markdown (standard library only).

    scripts/eval_summary.py RESULTS.json [--default ensemble]

Prints (1) the pooled RMSE of every method per protocol with the lowest marked and the default's
ratio to the best other method; (2) per activity, the default against the best other method and
the best interpolation (linear, spline), with the protocols where the default is worse than the
best interpolation by more than 25 %.
"""
import argparse
import json
import math

INTERP = ("linear", "spline")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("--default", default="ensemble")
    a = ap.parse_args()
    r = json.load(open(a.results))
    cell = {(c["method"], c["protocol"], c["activity"]): c["rmse_cm"] for c in r["cells"]}
    methods, protocols, acts = r["methods"], r["protocols"], r["activities"]
    d = a.default

    def v(m, p, act="all"):
        x = cell.get((m, p, act))
        return x if x is not None and math.isfinite(x) else None

    print("| protocol | " + " | ".join(methods) + " | default / best other |")
    print("|---|" + "---:|" * len(methods) + "---:|")
    for p in protocols:
        vals = {m: v(m, p) for m in methods}
        got = [x for x in vals.values() if x is not None]
        if not got:
            continue
        best = min(got)
        row = []
        for m in methods:
            x = vals[m]
            row.append("–" if x is None else (f"**{x:.2f}**" if x == best else f"{x:.2f}"))
        others = [x for m, x in vals.items() if m != d and x is not None]
        ratio = f"{vals[d] / min(others):.2f}×" if vals.get(d) is not None and others else "–"
        print(f"| {p} | " + " | ".join(row) + f" | {ratio} |")
    print()
    print("| activity | protocol | default | best other (method) | best interpolation | default / best interpolation |")
    print("|---|---|---:|---:|---:|---:|")
    flagged = []
    for act in acts:
        if act == "all":
            continue
        for p in protocols:
            x = v(d, p, act)
            if x is None:
                continue
            others = [(v(m, p, act), m) for m in methods if m != d and v(m, p, act) is not None]
            interp = [v(m, p, act) for m in INTERP if v(m, p, act) is not None]
            bo = min(others) if others else (None, "")
            bi = min(interp) if interp else None
            ratio = x / bi if bi else float("nan")
            if ratio > 1.25:
                flagged.append(f"{act} {p}: {x:.2f} against {bi:.2f}")
            print(f"| {act} | {p} | {x:.2f} | {bo[0]:.2f} ({bo[1]}) | {bi:.2f} | {ratio:.2f} |")
    print()
    print("Worse than the best interpolation by more than 25 %: " + ("; ".join(flagged) if flagged else "none") + ".")


if __name__ == "__main__":
    main()
