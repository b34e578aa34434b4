#!/usr/bin/env python3
"""Gap filling on real marker files (issue 13): every method of `ban recover` on the same seeded
damage of the C3D and TRC files in $BAN_DATA_DIR/markers, pooled RMSE per protocol.

    scripts/marker_table.py OUT_DIR [BAN] [--set=all|heldout] [--model=DIR] [--redo=M1,M2] [--protocols=P1,P2] [--methods=M1,M2] [--seeds=1,2,3]
        BAN: the ban executable (default build/bin/ban)
        --set=all (default): the first dynamic trial of each OpenCap subject, the CMU 41-marker
            files and five vendor files, in one table
        --set=fit: three dynamic trials of each OpenCap subject not held out (A, B, D, E), to fit
            the classical members' priors on (scripts/fit_priors.py)
        --set=heldout: every dynamic trial of the OpenCap subjects held out of the marker model's
            training (C and F: scripts/marker_split.py) and the CMU 41-marker files, one table each
        --model=DIR: a folder holding a marker model (ban-<tag>.pt, from scripts/train_markers.sh;
            the shipped one is models/markers). Adds the columns `ban` (the model alone) and
            `classical` (the default fill without any model: `ban recover --no-model`), and the
            default (`ensemble`) and `auto` run with DIR on BAN_MODEL_PATH too. The shipped
            models/markers is searched first, so a candidate of the same tag (opencap51) is
            measured by the `ban` column only, unless it replaces the shipped file.
        --redo: rerun these methods even where OUT_DIR/files has their rows (after a change to them)
        --protocols: only these of the protocols below (a quick look; the tables show only them)
        --methods: only these methods (default: the set's columns above)
        --seeds: the damage seeds (default 1: one damaged copy of each file per protocol); every
            seed is one more gap per file and protocol in the pooled tables

Writes OUT_DIR/results.md (pooled tables, millimetres) and OUT_DIR/results.json (every file).
Temporary CSVs go to OUT_DIR/work and are removed at the end; OUT_DIR/files keeps each finished
file's rows, so a rerun continues where it stopped and runs only the (protocol, method) pairs a
file lacks. Damage: `ban corrupt` (one marker missing for 0.1, 0.25, 0.5, 1 or 2 s; 20 % of the
markers missing in 0.5 s stretches), one copy per seed and file; cells missing in the file itself are not
scored. A method that cannot run on a file (the model on another marker set) gets no row there.
"""
import json, os, shutil, subprocess, sys, time
from pathlib import Path

MEMBERS = ["rigid-body", "pattern", "sr-l1", "pca", "lrmc", "spline", "linear"]
CLASSICAL = ["ensemble", "auto", "rigid-body", "pattern", "sr-l1", "pca", "lrmc", "spline", "linear"]
WITH_MODEL = ["ensemble", "auto", "ban", "classical", "rigid-body", "pattern", "sr-l1", "pca", "lrmc", "spline",
              "linear"]
PROTOCOLS = ["long-gap:0.1", "long-gap:0.25", "long-gap:0.5", "long-gap:1", "long-gap:2", "random:0.2"]
SEEDS = [1]


def files(data, which):
    """(group, file) pairs of the set `which`."""
    m = data / "markers"
    cmu = [("CMU 41 markers (cmu41/)", f) for f in sorted((m / "cmu41").glob("*.c3d"))]
    if which == "fit":  # for fitting priors: three trials of each subject the marker model trains or validates on
        out = []
        for subject in sorted((m / "opencap51").iterdir()):
            if subject.is_dir() and subject.name[4] not in "CF":
                out += [("OpenCap 51 markers, subjects A, B, D and E", t) for t in sorted(subject.glob("*.trc"))
                        if "static" not in t.name.lower()][:3]
        return [(g, f) for g, f in out if f.exists()]
    if which == "heldout":
        out = []
        for subject in sorted((m / "opencap51").iterdir()):
            if subject.is_dir() and subject.name[4] in "CF":
                out += [("OpenCap 51 markers, held-out subjects C and F", t) for t in sorted(subject.glob("*.trc"))
                        if "static" not in t.name.lower()]
        return [(g, f) for g, f in out + cmu if f.exists()]
    out = list(cmu)
    for subject in sorted((m / "opencap51").iterdir()):
        if subject.is_dir():  # the first dynamic trial of each person
            out += [("all", t) for t in sorted(subject.glob("*.trc")) if "static" not in t.name.lower()][:1]
    # Vendor samples; not the Vicon Nexus file (171 points: 63 pyCGM2 model outputs such as angles
    # and forces, which recovery keeps out of every fill since session 21, and 80 virtual points
    # computed from its 28 markers: a table of it would mostly measure those) nor the 4,007-frame
    # ART file (its run time).
    out += [("all", m / "samples/c3d" / n) for n in ("motionanalysis_eva5__Gait.c3d",
                                                    "codamotion_mdf__ADemo1_pc_float.c3d",
                                                    "c3dorg_sample01__Eb015pr.c3d")]
    out += [("all", m / "samples/trc" / n) for n in ("opensim__subject01_walk1.trc", "btk__Anto.trc")]
    return [("all", f) for _, f in out if f.exists()]


def recover_command(method, model_dir):
    """The `ban recover` arguments and environment of a table column."""
    env = dict(os.environ)
    env.pop("BAN_MODEL_PATH", None)
    if method == "classical":
        return ["--method", "ensemble", "--no-model"], env
    if method == "ban":
        model = sorted(Path(model_dir).glob("ban-*.pt"))[0]
        return ["--method", "ban", "--model", str(model)], env
    if model_dir and method in ("ensemble", "auto"):
        env["BAN_MODEL_PATH"] = str(Path(model_dir).resolve())
    return ["--method", method], env


def run(*args, env=None):
    return subprocess.run(list(map(str, args)), check=True, capture_output=True, text=True, env=env).stdout


def to_mm(rmse, units):
    return rmse * {"mm": 1.0, "cm": 10.0, "m": 1000.0}.get(units, float("nan"))


def main():
    opts = dict(a[2:].split("=", 1) for a in sys.argv[1:] if a.startswith("--") and "=" in a)
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    redo = set(opts["redo"].split(",")) if "redo" in opts else set()
    if len(args) < 1:
        sys.exit(__doc__)
    root = Path(__file__).resolve().parent.parent
    out = Path(args[0])
    ban = args[1] if len(args) > 1 else str(root / "build/bin/ban")
    model_dir = opts.get("model", "")
    methods = WITH_MODEL if model_dir else CLASSICAL
    if opts.get("set") == "fit":
        methods = MEMBERS
    if "methods" in opts:
        methods = opts["methods"].split(",")
    global PROTOCOLS, SEEDS
    if "seeds" in opts:
        SEEDS = [int(v) for v in opts["seeds"].split(",")]
    if "protocols" in opts:
        PROTOCOLS = [p for p in PROTOCOLS if p in opts["protocols"].split(",")]
    data = Path(os.environ.get("BAN_DATA_DIR", root.parent / "shared/data"))
    work = out / "work"
    work.mkdir(parents=True, exist_ok=True)
    started = time.time()
    rows = []
    cache = out / "files"  # one JSON per file: a rerun runs only what a file lacks
    cache.mkdir(exist_ok=True)
    for group, f in files(data, opts.get("set", "all")):
        name = f.parent.name + "/" + f.name
        done = cache / (name.replace("/", "__") + ".json")
        file_rows = [r for r in json.loads(done.read_text()) if r["method"] not in redo] if done.exists() else []
        have = {(r["protocol"], r["method"], r.get("seed", 1)) for r in file_rows}
        skipped = {(r["protocol"], r.get("seed", 1)) for r in file_rows if r.get("skipped")}
        todo = [(p, m, s) for p in PROTOCOLS for s in SEEDS for m in methods
                if (p, m, s) not in have and (p, s) not in skipped]
        if todo:
            file_rows += run_file(ban, f, name, todo, work, model_dir)
            done.write_text(json.dumps(file_rows) + "\n")
            print(f"{name}: done ({time.time() - started:.0f} s)", file=sys.stderr)
        rows += [dict(r, group=group) for r in file_rows
                 if not r.get("skipped") and not r.get("unscored") and not r.get("cannot")
                 and r["method"] in methods and r["protocol"] in PROTOCOLS and r.get("seed", 1) in SEEDS]
    shutil.rmtree(work)
    (out / "results.json").write_text(json.dumps(rows, indent=1) + "\n")
    write_markdown(out, rows, methods, time.time() - started)


def run_file(ban, f, name, todo, work, model_dir):
    """Rows of the (protocol, method, seed) triples in `todo` on file f (a skipped protocol: one row saying so)."""
    file_rows = []
    truth = work / "truth.csv"
    run(ban, "convert", f, "-o", truth)
    for protocol in dict.fromkeys(p for p, _, _ in todo):
        for seed in dict.fromkeys(s for p, _, s in todo if p == protocol):
            damaged = work / "damaged.csv"
            try:
                run(ban, "corrupt", truth, "--protocol", protocol, "--seed", seed, "-o", damaged)
            except subprocess.CalledProcessError as e:  # e.g. a clip shorter than the gap
                print(f"skip {name} {protocol}: {e.stderr.strip()}", file=sys.stderr)
                file_rows.append({"file": name, "protocol": protocol, "seed": seed, "method": "", "skipped": True})
                continue
            for method in [m for p, m, s in todo if p == protocol and s == seed]:
                filled = work / "filled.csv"
                method_args, env = recover_command(method, model_dir)
                t0 = time.time()
                try:
                    run(ban, "recover", damaged, *method_args, "-o", filled, env=env)
                except subprocess.CalledProcessError as e:
                    if method != "ban":
                        raise
                    # the model's markers are not the file's
                    file_rows.append({"file": name, "protocol": protocol, "seed": seed, "method": method,
                                      "cannot": e.stderr.strip()[:200]})
                    continue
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


def table(rows, methods):
    cols = [m for m in methods if any(r["method"] == m for r in rows)]
    lines = ["| protocol | " + " | ".join(cols) + " |", "|---|" + "---:|" * len(cols)]
    for p in PROTOCOLS:
        vals = [pooled(rows, p, m) for m in cols]
        best = min((v for v in vals if v == v), default=float("nan"))
        lines.append(f"| {p} | " + " | ".join(("**%.1f**" if v == best else "%.1f") % v for v in vals) + " |")
    return lines


def write_markdown(out, rows, methods, wall):
    lines = ["# Marker gap filling: real C3D and TRC files, pooled RMSE (mm) over the hidden samples", "",
             "Generated by `scripts/marker_table.py` ({:.0f} s for this run; files already measured are "
             "read back from OUT/files). Lowest per row in bold.".format(wall)]
    for group in dict.fromkeys(r["group"] for r in rows):
        g = [r for r in rows if r["group"] == group]
        nfiles = len({r["file"] for r in g})
        lines += ["", f"## {group if group != 'all' else 'Every file'} ({nfiles} files)", ""] + table(g, methods)
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
