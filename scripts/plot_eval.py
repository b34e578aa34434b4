#!/usr/bin/env python3
"""RMSE against gap length (one joint; extremity joint) for every method of a results.json, as SVG.

    scripts/plot_eval.py RESULTS.json OUT.svg [--ymax CM]

Standard library only (the same look as scripts/plot_training.py).
"""
import argparse
import json

W, H, M = 420, 300, 50
COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
          "#17becf", "#ff7f0e", "#000000", "#aec7e8"]


def panel(x0, title, lines, ymax):
    out = [f'<g transform="translate({x0},0)">',
           f'<rect x="{M}" y="{M/2}" width="{W-M-10}" height="{H-1.5*M}" fill="none" stroke="#999"/>',
           f'<text x="{W/2}" y="16" text-anchor="middle" font-size="12">{title}</text>',
           f'<text x="{W/2}" y="{H-8}" text-anchor="middle" font-size="12">gap length (s)</text>',
           f'<text x="12" y="{H/2}" transform="rotate(-90 12 {H/2})" text-anchor="middle" font-size="12">RMSE (cm)</text>']
    xs = [0.5, 1.0, 1.5, 2.0]
    px = lambda x: M + (W - M - 10) * (x - 0.4) / 1.7
    py = lambda y: M / 2 + (H - 1.5 * M) * (1 - min(y, ymax) / ymax)
    for k in range(5):
        out.append(f'<text x="{M-4}" y="{py(ymax*k/4)+4}" text-anchor="end" font-size="10">{ymax*k/4:.0f}</text>')
    for x in xs:
        out.append(f'<text x="{px(x)}" y="{H-M+14}" text-anchor="middle" font-size="10">{x}</text>')
    for c, (name, pts) in enumerate(lines):
        col = COLORS[c % len(COLORS)]
        width = 3 if c == 0 else 1.5
        out.append(f'<polyline fill="none" stroke="{col}" stroke-width="{width}" points="' +
                   " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in pts) + '"/>')
        out.append(f'<text x="{M+8}" y="{M/2 + 14 + 13*c}" font-size="11" fill="{col}">{name}</text>')
    out.append("</g>")
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("out")
    ap.add_argument("--ymax", type=float, default=20.0)
    a = ap.parse_args()
    r = json.load(open(a.results))
    cell = {(c["method"], c["protocol"], c["activity"]): c["rmse_cm"] for c in r["cells"]}
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{2*W}" height="{H}" font-family="sans-serif">',
           '<rect width="100%" height="100%" fill="white"/>']
    for i, (kind, title) in enumerate([("long-gap", "one joint missing"), ("extremity", "a knee, ankle, elbow or wrist missing")]):
        lines = []
        for m in r["methods"]:
            pts = [(s, cell[(m, f"{kind}:{s:g}", "all")]) for s in (0.5, 1.0, 1.5, 2.0)
                   if cell.get((m, f"{kind}:{s:g}", "all")) is not None]
            if pts:
                lines.append((m, pts))
        svg += panel(i * W, title, lines, a.ymax)
    svg.append("</svg>")
    open(a.out, "w").write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main()
