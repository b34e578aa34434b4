"""A libban clip in a Blender scene: a parent empty holding the clip's metadata as custom
properties and one child empty per joint or marker, keyed on location.

Conventions: clip frame f is scene frame f + 1; positions are in metres in Blender (scaled from
the file's unit, which the parent remembers) and turned so the file's up axis is Blender's Z
(Y-up files: Blender (x, y, z) = file (x, -z, y)). A sample is observed exactly when all three
location curves have a key at its frame; read_keys turns the keys back into a ban.Motion in the
file's own units and axes."""

import json
import os

import bpy
import numpy as np

_METRES = {"mm": 0.001, "cm": 0.01, "m": 1.0, "in": 0.0254}


def _scale(units, file_unit_metres):
    """Metres per unit of the clip (1 for 'file' clips of unknown size: values kept as they are)."""
    if units == "file":
        return file_unit_metres if file_unit_metres > 0 else 1.0
    return _METRES[units]


def _to_blender(p, up):
    """[..., 3] file axes -> Blender axes."""
    if up == "Z":
        return p
    return np.stack([p[..., 0], -p[..., 2], p[..., 1]], axis=-1)


def _from_blender(p, up):
    if up == "Z":
        return p
    return np.stack([p[..., 0], p[..., 2], -p[..., 1]], axis=-1)


def _up_axis(choice, path):
    if choice != "AUTO":
        return choice
    return "Z" if path.lower().endswith(".c3d") else "Y"


def _location_curves(obj, create):
    """The three location F-curves of obj (None where absent and not created)."""
    if obj.animation_data is None:
        if not create:
            return [None, None, None]
        obj.animation_data_create()
    action = obj.animation_data.action
    if action is None:
        if not create:
            return [None, None, None]
        action = bpy.data.actions.new(obj.name + "Action")
        obj.animation_data.action = action
    curves = []
    for axis in range(3):
        fc = action.fcurves.find("location", index=axis)
        if fc is None and create:
            fc = action.fcurves.new("location", index=axis, action_group=obj.name)
        curves.append(fc)
    return curves


def _add_keys(fc, frames, values, key_type):
    """Appends keys at scene `frames` (no key must exist there) with `values`."""
    start = len(fc.keyframe_points)
    fc.keyframe_points.add(len(frames))
    for k, (f, v) in enumerate(zip(frames, values)):
        kp = fc.keyframe_points[start + k]
        kp.co = (float(f), float(v))
        kp.interpolation = "LINEAR"
        kp.type = key_type
    fc.update()


def import_clip(context, motion, path, up_choice):
    """Creates the parent empty and one keyed child per joint; returns the parent."""
    up = _up_axis(up_choice, path)
    scale = _scale(motion.units, motion.file_unit_metres)
    scene = context.scene
    scene.render.fps = max(1, round(motion.fps))
    scene.render.fps_base = scene.render.fps / motion.fps
    scene.frame_start = 1
    scene.frame_end = max(1, motion.frames)
    name = os.path.splitext(os.path.basename(path))[0]
    parent = bpy.data.objects.new(name, None)
    parent.empty_display_type = "PLAIN_AXES"
    context.collection.objects.link(parent)
    parent["ban_clip"] = 1
    parent["ban_joints"] = json.dumps(motion.joints)
    parent["ban_parents"] = json.dumps(list(motion.parents))
    parent["ban_fps"] = motion.fps
    parent["ban_frames"] = motion.frames
    parent["ban_units"] = motion.units
    parent["ban_file_unit_metres"] = motion.file_unit_metres
    parent["ban_first_frame"] = motion.first_frame
    parent["ban_up"] = up
    parent["ban_source"] = path
    positions = _to_blender(np.asarray(motion.positions) * scale, up)
    observed = np.asarray(motion.observed)
    for j, joint in enumerate(motion.joints):
        empty = bpy.data.objects.new(joint, None)
        empty.empty_display_type = "SPHERE"
        empty.empty_display_size = 0.02
        empty.parent = parent
        empty["ban_joint"] = j
        context.collection.objects.link(empty)
        frames = np.nonzero(observed[:, j])[0]
        for axis, fc in enumerate(_location_curves(empty, create=True)):
            _add_keys(fc, frames + 1, positions[frames, j, axis], "KEYFRAME")
    return parent


def clip_children(parent):
    """Joint index -> child empty."""
    return {c["ban_joint"]: c for c in parent.children if "ban_joint" in c}


def selected_targets(context):
    """Selected clips: parent empty -> set of joint indices (all joints when the parent is selected)."""
    targets = {}
    for obj in context.selected_objects:
        if obj.get("ban_clip"):
            targets.setdefault(obj, set()).update(clip_children(obj))
        elif "ban_joint" in obj and obj.parent is not None and obj.parent.get("ban_clip"):
            targets.setdefault(obj.parent, set()).add(obj["ban_joint"])
    return targets


def read_keys(parent, for_export=False):
    """The clip as a ban.Motion in the file's units and axes: a sample is observed where all three
    location curves of its empty have a key at its frame (keys of any type; off-frame keys and keys
    outside the clip are ignored). for_export: a 'file'-unit clip of known size comes out in mm."""
    import ban
    joints = json.loads(parent["ban_joints"])
    frames = int(parent["ban_frames"])
    units = parent["ban_units"]
    fum = float(parent["ban_file_unit_metres"])
    scale = _scale(units, fum)
    blender = np.full((frames, len(joints), 3), np.nan)
    for j, child in clip_children(parent).items():
        per_axis = []
        for fc in _location_curves(child, create=False):
            values = {}
            if fc is not None:
                co = np.empty(2 * len(fc.keyframe_points))
                fc.keyframe_points.foreach_get("co", co)
                for f, v in zip(co[0::2], co[1::2]):
                    k = int(round(f)) - 1
                    if abs(f - round(f)) < 1e-6 and 0 <= k < frames:
                        values[k] = v
            per_axis.append(values)
        for k in set(per_axis[0]) & set(per_axis[1]) & set(per_axis[2]):
            blender[k, j] = [per_axis[a][k] for a in range(3)]
    positions = _from_blender(blender, parent["ban_up"]) / scale
    motion = ban.Motion(positions, joints, float(parent["ban_fps"]), units=units,
                        parents=json.loads(parent["ban_parents"]), first_frame=int(parent["ban_first_frame"]),
                        file_unit_metres=fum)
    if for_export and units == "file" and fum > 0:
        motion = motion.to_units("mm")
    return motion


def has_gaps(motion, joints):
    observed = np.asarray(motion.observed)
    return any(not observed[:, j].all() for j in joints)


def insert_fills(parent, joints, recovery):
    """Inserts the filled samples of `joints` from `recovery` (ban.recover of read_keys(parent)) as
    BREAKDOWN keys. Returns (gaps filled, gaps left open, samples keyed)."""
    children = clip_children(parent)
    scale = _scale(parent["ban_units"], float(parent["ban_file_unit_metres"]))
    positions = _to_blender(np.asarray(recovery.motion.positions) * scale, parent["ban_up"])
    filled = left_open = samples = 0
    for g in recovery.gaps:
        j = g["joint_index"]
        if j not in joints or j not in children:
            continue
        if not g["filled"]:
            left_open += 1
            continue
        rows = np.arange(g["first"], g["first"] + g["length"])
        for axis, fc in enumerate(_location_curves(children[j], create=True)):
            _add_keys(fc, rows + 1, positions[rows, j, axis], "BREAKDOWN")
        filled += 1
        samples += len(rows)
    return filled, left_open, samples
