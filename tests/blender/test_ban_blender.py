"""Headless test of the ban_blender add-on (run by tests/blender/run.sh):

  blender -b --factory-startup --python-exit-code 1 --python test_ban_blender.py -- \
      --ban-python <build>/python --data <BAN_DATA_DIR> --work <tmp> --out <dir>

Enables the add-on from the user add-ons folder, imports a real CMU clip with gaps (cut with
ban.corrupt, written as C3D), fills it with the default method and a maximum gap, checks the
filled keys against the truth and against ban.recover, that observed keys are unchanged and that
long gaps stayed open, exports it, and draws the Dope Sheet's keys as a picture. Any failure
raises, which makes Blender exit 1."""

import argparse
import os
import shutil
import subprocess
import sys

import bpy
import numpy as np

args = argparse.ArgumentParser()
args.add_argument("--ban-python", required=True)
args.add_argument("--data", required=True)
args.add_argument("--work", required=True)
args.add_argument("--out", required=True)
opts = args.parse_args(sys.argv[sys.argv.index("--") + 1:])
sys.path.insert(0, opts.ban_python)
import ban  # noqa: E402

MAX_GAP = 0.75  # seconds


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def find_clip():
    root = os.path.join(opts.data, "cmu")
    with open(os.path.join(root, "manifest.tsv")) as f:
        header = f.readline().rstrip("\n").split("\t")
        for line in f:
            row = dict(zip(header, line.rstrip("\n").split("\t")))
            if row["format"] == "amc" and row["activity"] == "running":
                return os.path.join(root, row["path"]), os.path.join(root, row["skeleton"])
    raise AssertionError("no running AMC clip in the manifest")


def keys_of(obj):
    """{axis: {scene frame: (value, type)}} of obj's location curves."""
    out = {}
    if obj.animation_data and obj.animation_data.action:
        for fc in obj.animation_data.action.fcurves:
            if fc.data_path == "location":
                out[fc.array_index] = {int(round(k.co[0])): (k.co[1], k.type) for k in fc.keyframe_points}
    return out


def clip_objects():
    parents = [o for o in bpy.data.objects if o.get("ban_clip")]
    check(len(parents) == 1, f"one clip parent expected, found {len(parents)}")
    children = {c["ban_joint"]: c for c in parents[0].children}
    return parents[0], children


def blender_positions(children, joints, frames):
    """Blender keys -> file axes (Y up) in mm, NaN where no key: the inverse of the import mapping."""
    p = np.full((frames, len(joints), 3), np.nan)
    for j, child in children.items():
        k = keys_of(child)
        for f in range(frames):
            if all(f + 1 in k.get(a, {}) for a in range(3)):
                x, y, z = (k[a][f + 1][0] for a in range(3))
                p[f, j] = (x * 1000.0, z * 1000.0, -y * 1000.0)
    return p


def all_keys(children):
    return {j: keys_of(c) for j, c in children.items()}


def draw_dope_sheet(children, joints, frames, truth_missing, open_mask, svg_path, png_path):
    """An SVG of every empty's keys over time, in the Dope Sheet's colours: observed keys (type
    KEYFRAME) as white diamonds, filled keys (BREAKDOWN) as small cyan ones, gaps left open as a
    red band. Drawn from the keys in this scene, not a screenshot."""
    cell, row, left, top = 6, 14, 90, 56
    width, height = left + frames * cell + 20, top + len(joints) * row + 50
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif">',
           f'<rect width="{width}" height="{height}" fill="#2b2b2b"/>',
           f'<text x="10" y="22" fill="#e6e6e6" font-size="13">Keyframes after bpy.ops.ban.fill_gaps '
           f'(method ensemble, max gap {MAX_GAP:g} s), CMU 09_01: {len(joints)} empties x {frames} frames</text>',
           '<text x="10" y="38" fill="#9a9a9a" font-size="11">drawn from the scene\'s keyframes by the headless '
           'test, not a screenshot</text>']
    for j, name in enumerate(joints):
        y = top + j * row
        out.append(f'<rect x="{left}" y="{y}" width="{frames * cell}" height="{row - 2}" fill="{"#353535" if j % 2 else "#303030"}"/>')
        out.append(f'<text x="{left - 6}" y="{y + 10}" fill="#cfcfcf" font-size="9" text-anchor="end">{name}</text>')
        k = keys_of(children[j]).get(0, {})
        for f in range(frames):
            cx, cy = left + f * cell + cell / 2, y + (row - 2) / 2
            if open_mask[f, j]:
                out.append(f'<rect x="{left + f * cell}" y="{y + 3}" width="{cell}" height="{row - 8}" fill="#a33"/>')
            elif f + 1 in k:
                big = k[f + 1][1] == "KEYFRAME"
                r = 2.8 if big else 2.0
                colour = "#e8e8e8" if big else "#54bfed"
                out.append(f'<path d="M{cx} {cy - r} L{cx + r} {cy} L{cx} {cy + r} L{cx - r} {cy} Z" fill="{colour}" stroke="#111" stroke-width="0.4"/>')
    for f in range(0, frames + 1, 20):
        x = left + f * cell
        out.append(f'<text x="{x}" y="{top - 6}" fill="#9a9a9a" font-size="9" text-anchor="middle">{f + 1}</text>')
    ly = top + len(joints) * row + 22
    out.append(f'<path d="M{left + 4} {ly - 3} l3 3 l-3 3 l-3 -3 Z" fill="#e8e8e8"/><text x="{left + 14}" y="{ly + 3}" fill="#cfcfcf" font-size="11">observed (KEYFRAME)</text>')
    out.append(f'<path d="M{left + 164} {ly - 2} l2 2 l-2 2 l-2 -2 Z" fill="#54bfed"/><text x="{left + 174}" y="{ly + 3}" fill="#cfcfcf" font-size="11">filled by ban (BREAKDOWN)</text>')
    out.append(f'<rect x="{left + 350}" y="{ly - 4}" width="8" height="8" fill="#a33"/><text x="{left + 364}" y="{ly + 3}" fill="#cfcfcf" font-size="11">gap longer than {MAX_GAP:g} s, left open (no key)</text>')
    out.append("</svg>")
    with open(svg_path, "w") as f:
        f.write("\n".join(out))
    if shutil.which("rsvg-convert"):
        subprocess.run(["rsvg-convert", "-o", png_path, svg_path], check=True)


def main():
    import addon_utils  # noqa: F401
    bpy.ops.preferences.addon_enable(module="ban_blender")
    addon = sys.modules["ban_blender"]
    check(addon.__file__.startswith(os.path.join(opts.work, "scripts", "addons")),
          f"the add-on loaded from {addon.__file__}, not the user add-ons folder")
    check(hasattr(bpy.ops.ban, "fill_gaps") and hasattr(bpy.types, "BAN_PT_panel"), "operators and panel registered")

    amc, asf = find_clip()
    truth = ban.read(amc, asf=asf).to_units("mm")
    damaged = ban.corrupt(ban.corrupt(truth, "random:0.4", seed=7), "long-gap:1.0:rtibia", seed=2)
    path = os.path.join(opts.work, "damaged.c3d")
    ban.write(damaged, path)
    source = ban.read(path)  # what the add-on reads (C3D stores float32)
    frames, joints = source.frames, source.joints

    # Empty selection first: nothing to do, nothing changed.
    bpy.ops.object.select_all(action="DESELECT")
    check(bpy.ops.ban.fill_gaps() == {"CANCELLED"} and "nothing selected" in addon.last_report, addon.last_report)

    check(bpy.ops.ban.import_motion(filepath=path, up_axis="Y") == {"FINISHED"}, addon.last_report)
    print("import:", addon.last_report)
    parent, children = clip_objects()
    check(len(children) == len(joints) == 31, f"{len(children)} empties")
    check(bpy.context.scene.render.fps == 120, "scene at the clip's frame rate")
    observed = np.asarray(source.observed)
    for j, child in children.items():
        k = keys_of(child)
        for a in range(3):
            check(sorted(k.get(a, {})) == [f + 1 for f in np.nonzero(observed[:, j])[0]],
                  f"{joints[j]}: a key at every observed frame and none at a missing one")
    before = all_keys(children)
    imported = blender_positions(children, joints, frames)
    check(np.allclose(imported[observed], np.asarray(source.positions)[observed], atol=1e-3), "imported values")

    # What the add-on will hand to ban.recover: the clip read back from its keys (float32 values).
    keyed = sys.modules["ban_blender.clip"].read_keys(parent)
    check(np.allclose(np.asarray(keyed.positions)[observed], np.asarray(source.positions)[observed], atol=1e-3)
          and (np.asarray(keyed.observed) == observed).all(), "the keys read back as the clip")

    # Fill the whole clip (the parent selected), with a maximum gap.
    bpy.ops.object.select_all(action="DESELECT")
    parent.select_set(True)
    check(bpy.ops.ban.fill_gaps(method="ensemble", max_gap=MAX_GAP) == {"FINISHED"}, addon.last_report)
    print("fill:", addon.last_report)
    expected_open = [g for g in ban.recover(source, method="linear").gaps if g["seconds"] > MAX_GAP]
    check(expected_open, "the long gap is there")
    check(f"{len(expected_open)} left open" in addon.last_report and "with ensemble" in addon.last_report,
          addon.last_report)

    after = all_keys(children)
    # Observed keys unchanged: same frames, values and type.
    unchanged = 0
    for j in children:
        for a in range(3):
            for f, key in before[j].get(a, {}).items():
                check(after[j][a].get(f) == key, f"{joints[j]} axis {a} frame {f}: observed key changed")
                unchanged += 1
    # Every new key is a BREAKDOWN at a missing sample; long gaps got none.
    open_mask = np.zeros_like(observed)
    for g in expected_open:
        open_mask[g["first"]:g["first"] + g["length"], g["joint_index"]] = True
    for j in children:
        for a in range(3):
            new = {f: key for f, key in after[j][a].items() if f not in before[j].get(a, {})}
            check(all(t == "BREAKDOWN" for _, t in new.values()), f"{joints[j]}: new keys are BREAKDOWN")
            want = sorted(f + 1 for f in range(frames) if not observed[f, j] and not open_mask[f, j])
            check(sorted(new) == want, f"{joints[j]}: keys at every filled sample, none in long gaps")

    # Values: against the truth (RMSE) and against ban.recover on the same clip.
    filled_mask = ~observed & ~open_mask
    got = blender_positions(children, joints, frames)
    err = got[filled_mask] - np.asarray(truth.positions)[filled_mask]
    rmse = float(np.sqrt(np.mean(err ** 2)))
    lin = np.asarray(ban.recover(source, method="linear").motion.positions)[filled_mask]
    rmse_linear = float(np.sqrt(np.mean((lin - np.asarray(truth.positions)[filled_mask]) ** 2)))
    direct = ban.recover(keyed, method="ensemble", max_gap=MAX_GAP)
    vs_direct = float(np.nanmax(np.abs(got[filled_mask] - np.asarray(direct.motion.positions)[filled_mask])))
    print(f"RESULT filled samples {int(filled_mask.sum())} in {sum(1 for g in direct.gaps if g['filled'])} gaps, "
          f"{len(expected_open)} gaps left open; RMSE against the truth {rmse:.2f} mm per coordinate "
          f"(linear interpolation: {rmse_linear:.2f} mm); max |Blender key - ban.recover| {vs_direct:.4f} mm; "
          f"observed keys unchanged: {unchanged}")
    check(np.isfinite(got[filled_mask]).all(), "filled keys are finite")
    # Keys hold float32 metres: ~1e-4 mm of rounding at these distances.
    check(vs_direct < 1e-2, f"Blender's keys are ban.recover's values (off by {vs_direct} mm)")
    check(rmse < rmse_linear, f"the ensemble ({rmse:.2f} mm) beats linear interpolation ({rmse_linear:.2f} mm)")

    # Selected empties with no gap left (all filled): says so, changes nothing.
    bpy.ops.object.select_all(action="DESELECT")
    complete = [children[j] for j in children if not open_mask[:, j].any()]
    for c in complete:
        c.select_set(True)
    check(bpy.ops.ban.fill_gaps(method="linear") == {"CANCELLED"} and "no gaps" in addon.last_report, addon.last_report)
    check(all_keys(children) == after, "a fill with no gaps changed keys")

    # Export (parent selected) and read back.
    bpy.ops.object.select_all(action="DESELECT")
    parent.select_set(True)
    out = os.path.join(opts.work, "filled.c3d")
    check(bpy.ops.ban.export_motion(filepath=out) == {"FINISHED"}, addon.last_report)
    print("export:", addon.last_report)
    back = ban.read(out)
    check(back.joints == joints and back.frames == frames, "exported clip's shape")
    np.testing.assert_array_equal(np.asarray(back.observed), ~open_mask)
    check(np.allclose(np.asarray(back.positions)[~open_mask], got[~open_mask], atol=1e-2), "exported values")

    draw_dope_sheet(children, joints, frames, ~observed, open_mask, os.path.join(opts.out, "blender-keys.svg"),
                    os.path.join(opts.out, "blender-keys.png"))
    bpy.ops.preferences.addon_disable(module="ban_blender")
    print("ban_blender test: OK")


main()
