#!/usr/bin/env python3
"""Gap filling on real marker files (issue 13): every classical method of `ban recover` on the
same seeded damage of the C3D and TRC files in $BAN_DATA_DIR/markers, pooled RMSE per protocol.

    scripts/marker_table.py OUT_DIR [BAN] [--redo M1,M2]
        BAN: the ban executable (default build/bin/ban); --redo: rerun these methods even where
        OUT_DIR/files has their rows (after a change to them)

Writes OUT_DIR/results.md (pooled table, millimetres) and OUT_DIR/results.json (every file).
No model is trained on markers: these are the fills that need none. Temporary CSVs go to
OUT_DIR/work and are removed at the end; OUT_DIR/files keeps each finished file's rows, so a
rerun continues where it stopped and runs only the (protocol, method) pairs a file lacks. Damage:
`ban corrupt` (one marker missing for 0.1, 0.25, 0.5, 1 or 2 s; 20 % of the markers missing in
0.5 s stretches), one seed per file; cells missing in the file itself are not scored.
"""
import json, os, shutil, subprocess, sys, time
from pathlib import Path

METHODS = ["ensemble", "auto", "rigid-body", "pattern", "sr-l1", "pca", "lrmc", "spline", "linear"]
PROTOCOLS = ["long-gap:0.1", "long-gap:0.25", "long-gap:0.5", "long-gap:1", "long-gap:2", "random:0.2"]
SEEDS = [1]


def files(data):
    m = data / "markers"
    out = sorted((m / "cmu41").glob("*.c3d"))
    for subject in sorted((m / "opencap51").iterdir()):
        if subject.is_dir():  # the first dynamic trial of each person
            out += [t for t in sorted(subject.glob("*.trc")) if "static" not in t.name.lower()][:1]
    # Vendor samples; not the Vicon Nexus file (171 points, most of them pyCGM2 model outputs such
    # as angles and forces, not markers) nor the 4,007-frame ART file (its run time).
    out += [m / "samples/c3d" / n for n in ("motionanalysis_eva5__Gait.c3d", "codamotion_mdf__ADemo1_pc_float.c3d",
                                             "c3dorg_sample01__Eb015pr.c3d")]
    out += [m / "samples/trc" / n for n in ("opensim__subject01_walk1.trc", "btk__Anto.trc")]
    return [f for f in out if f.exists()]


def run(*args):
    return subprocess.run(list(map(str, args)), check=True, capture_output=True, text=True).stdout


def to_mm(rmse, units):
    return rmse * {"mm": 1.0, "cm": 10.0, "m": 1000.0}.get(units, float("nan"))


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--redo")]
    redo = set()
    for a in sys.argv[1:]:
        if a.startswith("--redo"):
            redo |= set(a.split("=", 1)[1].split(",")) if "=" in a else set()
    if len(args) < 1:
        sys.exit(__doc__)
    root = Path(__file__).resolve().parent.parent
    out = Path(args[0])
    ban = args[1] if len(args) > 1 else str(root / "build/bin/ban")
    data = Path(os.environ.get("BAN_DATA_DIR", root.parent / "shared/data"))
    work = out / "work"
    work.mkdir(parents=True, exist_ok=True)
    started = time.time()
    rows = []
    cache = out / "files"  # one JSON per file: a rerun runs only what a file lacks
    cache.mkdir(exist_ok=True)
    for f in files(data):
        name = f.parent.name + "/" + f.name
        done = cache / (name.replace("/", "__") + ".json")
        file_rows = [r for r in json.loads(done.read_text()) if r["method"] not in redo] if done.exists() else []
        have = {(r["protocol"], r["method"]) for r in file_rows}
        skipped = {r["protocol"] for r in file_rows if r.get("skipped")}
        todo = [(p, m) for p in PROTOCOLS for m in METHODS if (p, m) not in have and p not in skipped]
        if todo:
            file_rows += run_file(ban, f, name, todo, work)
            done.write_text(json.dumps(file_rows) + "\n")
            print(f"{name}: done ({time.time() - started:.0f} s)", file=sys.stderr)
        rows += [r for r in file_rows if not r.get("skipped") and not r.get("unscored") and r["method"] in METHODS and r["protocol"] in PROTOCOLS]
    shutil.rmtree(work)
    (out / "results.json").write_text(json.dumps(rows, indent=1) + "\n")
    write_markdown(out, rows, time.time() - started)


def run_file(ban, f, name, todo, work):
    """Rows of the (protocol, method) pairs in `todo` on file f (a skipped protocol: one row saying so)."""
    file_rows = []
    truth = work / "truth.csv"
    run(ban, "convert", f, "-o", truth)
    for protocol in dict.fromkeys(p for p, _ in todo):
        for seed in SEEDS:
            damaged = work / "damaged.csv"
            try:
                run(ban, "corrupt", truth, "--protocol", protocol, "--seed", seed, "-o", damaged)
            except subprocess.CalledProcessError as e:  # e.g. a clip shorter than the gap
                print(f"skip {name} {protocol}: {e.stderr.strip()}", file=sys.stderr)
                file_rows.append({"file": name, "protocol": protocol, "seed": seed, "method": "", "skipped": True})
                continue
            for method in [m for p, m in todo if p == protocol]:
                filled = work / "filled.csv"
                t0 = time.time()
                run(ban, "recover", damaged, "--method", method, "-o", filled)
                seconds = time.time() - t0
                try:
                    s = json.loads(run(ban, "score", truth, filled, "--mask", damaged, "--json"))
                except subprocess.CalledProcessError:  # the damage hit only cells the file lacks
                    file_rows.append({"file": name, "protocol": protocol, "seed": seed, "method": method,
                                      "unscored": True})
                    continue
                file_rows.append({"file": name, "protocol": protocol, "seed": seed, "method": method,
                                  "entries": s["entries"], "rmse_mm": to_mm(s["rmse"], s["units"]), "seconds": seconds})
    return file_rows


def pooled(rows, protocol, method):
    cells = [r for r in rows if r["protocol"] == protocol and r["method"] == method and r["entries"] > 0]
    n = sum(r["entries"] for r in cells)
    return (sum(r["rmse_mm"] ** 2 * r["entries"] for r in cells) / n) ** 0.5 if n else float("nan")


def write_markdown(out, rows, wall):
    nfiles = len({r["file"] for r in rows})
    lines = [f"# Marker gap filling: {nfiles} real C3D and TRC files, pooled RMSE (mm) over the hidden samples", "",
             "Generated by `scripts/marker_table.py` ({:.0f} s for this run; files already measured are "
             "read back from OUT/files). Lowest per row in bold.".format(wall), "",
             "| protocol | " + " | ".join(METHODS) + " |", "|---|" + "---:|" * len(METHODS)]
    for p in PROTOCOLS:
        vals = [pooled(rows, p, m) for m in METHODS]
        best = min(v for v in vals if v == v)
        lines.append(f"| {p} | " + " | ".join(("**%.1f**" if v == best else "%.1f") % v for v in vals) + " |")
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
