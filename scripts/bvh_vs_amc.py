#!/usr/bin/env python3
"""Recover the CMU BVH conversion of a take and its AMC on the same damage (issue 16).

  PYTHONPATH=build/python BAN_DATA_DIR=../shared/data python3 scripts/bvh_vs_amc.py [--seeds 10] [--methods ensemble,ban]
      [--end-sites named|all|none] [--no-tip-damage] [--matched]

For every take that `cmu/bvh_samples/` and the AMC folders both hold, each seed hides 1 s (or
--seconds) on --per-seed joints at random frames, the same frames and the same points of the body
in both files (the joint pairs `models/conventions/cmu-bvh.tsv` marks `same`, End Sites included
where the BVH has them). A BVH with a frame more than its AMC is aligned by the root trajectory. Both are recovered
with no flag and no map (`ban.recover`, as `ban recover` does), and scored on the hidden samples.
The BVH is the AMC scaled (cgspeed's conversion), so its errors are brought to ASF units by the
least-squares scale between the two files' root trajectories. Prints per take and pooled RMSE and
the ratio BVH / AMC.
"""
import argparse
import glob
import math
import os
import random

import numpy as np

import ban

HERE = os.path.dirname(os.path.abspath(__file__))


def convention(bvh_joints):
    """(cmu, bvh) pairs at the same point for a file with `bvh_joints`; per BVH joint, the CMU joints
    it only stands in for. Rows for one CMU joint are alternatives: the first the file has wins."""
    same, near, taken = [], {}, set()
    with open(os.path.join(HERE, "..", "models", "conventions", "cmu-bvh.tsv")) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            bvh, cmu, kind = line.rstrip("\n").split("\t")[:3]
            if kind == "-" or bvh not in bvh_joints or cmu in taken:
                continue
            taken.add(cmu)
            if kind == "same":
                same.append((cmu, bvh))
            else:
                near.setdefault(bvh, []).append(cmu)
    return same, near


def aligned(amc, bvh):
    """The BVH's frames that are the AMC's (some conversions add a first frame), and the
    least-squares scale BVH units -> ASF units of the root trajectories; None if no offset fits."""
    ra = np.asarray(amc.positions)[:, amc.joints.index("root")]
    for off in range(0, bvh.frames - amc.frames + 1):
        rb = np.asarray(bvh.positions)[off:off + amc.frames, bvh.joints.index("Hips")]
        scale = float(np.sum(ra * rb) / np.sum(rb * rb))
        if np.sqrt(np.mean((ra - scale * rb) ** 2)) < 1e-3:
            pos = np.asarray(bvh.positions)[off:off + amc.frames]
            return ban.Motion(pos, bvh.joints, bvh.fps, bvh.units, parents=bvh.parents), scale
    return None, 0.0


def damage(motion, first, length, also=None):
    """Hide `length` frames from first[j] of each joint j, and of the joints also[j] lists."""
    pos = np.array(motion.positions)
    for j in first:
        for k in [j] + (also or {}).get(j, []):
            pos[first[j]:first[j] + length, k, :] = np.nan
    return ban.Motion(pos, motion.joints, motion.fps, motion.units, parents=motion.parents)


def hidden_sq(truth, filled, first, length, scale):
    """Squared error over the stretches `damage` hid (the joints of `first`), and their sample count."""
    d = (np.asarray(filled.positions) - np.asarray(truth.positions)) * scale
    return sum(float(np.sum(d[s:s + length, j, :] ** 2)) for j, s in first.items()), 3 * length * len(first)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--per-seed", type=int, default=4)
    ap.add_argument("--seconds", type=float, default=1.0)
    ap.add_argument("--methods", default="ensemble,ban")
    ap.add_argument("--end-sites", default="named", help="ban.read's end_sites for the BVH: named, all, none")
    ap.add_argument("--no-tip-damage", action="store_true",
                    help="hide only points other than End Sites (the same damage with and without them)")
    ap.add_argument("--matched", action="store_true",
                    help="the AMC also loses the tips the BVH lacks, where its hidden joint stands in for them")
    a = ap.parse_args()
    data = os.environ.get("BAN_DATA_DIR", os.path.join(HERE, "..", "..", "shared", "data"))
    cmu = os.path.join(data, "cmu")
    pooled = {m: [0.0, 0.0, 0] for m in a.methods.split(",")}  # amc sq, bvh sq, n
    for bvh_path in sorted(glob.glob(os.path.join(cmu, "bvh_samples", "*.bvh"))):
        take = os.path.basename(bvh_path)[:-4]
        amcs = glob.glob(os.path.join(cmu, "*", take + ".amc"))
        if not amcs:
            continue
        amc = ban.read(amcs[0])
        bvh = ban.read(bvh_path, end_sites=a.end_sites)
        bvh, scale = aligned(amc, bvh)
        if bvh is None:
            print(f"{take}: no BVH frames match the AMC's root trajectory: skipped")
            continue
        same, near = convention(set(bvh.joints))
        ja = {n: i for i, n in enumerate(amc.joints)}
        jb = {n: i for i, n in enumerate(bvh.joints)}
        both = [(ja[c], jb[b]) for c, b in same
                if c in ja and b in jb and not (a.no_tip_damage and b.endswith("_end"))]
        # matched: the AMC also loses the points the BVH file has no place for (its toe, finger and
        # head tips), which the model is given from the hidden BVH joint ('near' in the table).
        stand_in = {ja[c]: [ja[n] for n in near.get(b, []) if n in ja] for c, b in same if c in ja}
        length = int(round(a.seconds * amc.fps))
        for m in pooled:
            sa = sb = 0.0
            n = 0
            for seed in range(a.seeds):
                rng = random.Random(seed)
                chosen = rng.sample(both, a.per_seed)
                starts = [rng.randrange(0, amc.frames - length) for _ in chosen]
                fa = {i: s for (i, _), s in zip(chosen, starts)}
                fb = {k: s for (_, k), s in zip(chosen, starts)}
                da = damage(amc, fa, length, stand_in if a.matched else None)
                db = damage(bvh, fb, length)
                xa, na = hidden_sq(amc, ban.recover(da, method=m).motion, fa, length, 1.0)
                xb, _ = hidden_sq(bvh, ban.recover(db, method=m).motion, fb, length, scale)
                sa, sb, n = sa + xa, sb + xb, n + na
            pooled[m][0] += sa
            pooled[m][1] += sb
            pooled[m][2] += n
            amc_rmse, bvh_rmse = math.sqrt(sa / n), math.sqrt(sb / n)
            print(f"{take} {m}: AMC {amc_rmse:.4f}, BVH {bvh_rmse:.4f} (ASF units; scale {scale:.4f}; "
                  f"{len(both)} points at the same place), "
                  f"ratio {bvh_rmse / amc_rmse:.3f}", flush=True)
    for m, (sa, sb, n) in pooled.items():
        if n:
            print(f"pooled {m}: AMC {math.sqrt(sa / n):.4f}, BVH {math.sqrt(sb / n):.4f}, "
                  f"ratio {math.sqrt(sb / sa):.3f} ({n // 3} samples)")


if __name__ == "__main__":
    main()
