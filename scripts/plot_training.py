#!/usr/bin/env python3
"""Validation RMSE against steps and against wall time for trainer logs, as one SVG.

    scripts/plot_training.py OUT.svg LABEL=LOG.jsonl [LABEL=LOG.jsonl ...]

Reads the trainer's "val" records (mean_rmse_cm, step, seconds). Standard library only.
"""
import json
import sys

W, H, M = 420, 300, 50
COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]


def series(path):
    pts = []
    for line in open(path):
        r = json.loads(line)
        if r.get("type") == "val":
            pts.append((r["step"], r["seconds"] / 60.0, r["mean_rmse_cm"]))
    return pts


def panel(x0, data, xi, xlabel, ymax):
    xmax = max(p[xi] for _, pts in data for p in pts) or 1
    out = [f'<g transform="translate({x0},0)">',
           f'<rect x="{M}" y="{M/2}" width="{W-M-10}" height="{H-1.5*M}" fill="none" stroke="#999"/>',
           f'<text x="{W/2}" y="{H-8}" text-anchor="middle" font-size="12">{xlabel}</text>',
           f'<text x="12" y="{H/2}" transform="rotate(-90 12 {H/2})" text-anchor="middle" font-size="12">mean val RMSE (cm)</text>']
    for k in range(0, 5):
        y = M / 2 + (H - 1.5 * M) * (1 - k / 4)
        out.append(f'<text x="{M-4}" y="{y+4}" text-anchor="end" font-size="10">{ymax*k/4:.0f}</text>')
        xv = xmax * k / 4
        xx = M + (W - M - 10) * k / 4
        out.append(f'<text x="{xx}" y="{H-M+14}" text-anchor="middle" font-size="10">{xv:.0f}</text>')
    for c, (label, pts) in enumerate(data):
        path = " ".join(f"{M + (W-M-10) * p[xi] / xmax:.1f},{M/2 + (H-1.5*M) * (1 - min(p[2], ymax) / ymax):.1f}" for p in pts)
        out.append(f'<polyline fill="none" stroke="{COLORS[c % 4]}" stroke-width="1.5" points="{path}"/>')
        out.append(f'<text x="{W-20}" y="{M/2 + 16 + 14*c}" text-anchor="end" font-size="11" fill="{COLORS[c % 4]}">{label}</text>')
    out.append("</g>")
    return out


def main():
    out, logs = sys.argv[1], [a.split("=", 1) for a in sys.argv[2:]]
    data = [(label, series(path)) for label, path in logs]
    ymax = 12.0
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{2*W}" height="{H}" font-family="sans-serif">',
           '<rect width="100%" height="100%" fill="white"/>']
    svg += panel(0, data, 0, "training step", ymax) + panel(W, data, 1, "training wall time (min)", ymax)
    svg.append("</svg>")
    open(out, "w").write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main()
