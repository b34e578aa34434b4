"""ban_blender: motion-capture gap filling in Blender through libban's Python module `ban`.

A clip is imported as one empty per joint or marker under a parent empty, with location
keyframes at the observed samples only (a missing sample has no keyframe). Fill Gaps runs
ban.recover over the whole clip and inserts the filled samples of the selected empties as
keyframes of type 'BREAKDOWN', so the Dope Sheet shows which keys were filled; observed keys are
never touched. Export writes the empties back to C3D, TRC or CSV.

Needs the `ban` module importable from Blender's Python (Debian's Blender 3.4 uses the system
Python 3.11: `cmake --install build --prefix /usr/local` puts ban in
/usr/local/lib/python3.11/dist-packages, which it searches). See docs/python.md.
"""

bl_info = {
    "name": "libban gap filling",
    "author": "libban",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > ban",
    "description": "Import motion capture (C3D, TRC, BVH, AMC, CSV), fill its gaps with libban, export",
    "category": "Animation",
}

import bpy
from bpy.props import EnumProperty, FloatProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from . import clip as _clip

METHODS = [
    ("ensemble", "Ensemble", "BAN, LSTM, SR-L1 and interpolation weighted per gap by probe gaps (the default)"),
    ("ban", "BAN", "The bidirectional attention network alone"),
    ("lstm", "LSTM", "The masked bidirectional LSTM baseline"),
    ("fcnn", "FCNN", "The fully connected baseline"),
    ("sr-l1", "SR-L1", "Sparse representation over the shipped pose dictionary"),
    ("lrmc", "LRMC", "Low-rank matrix completion"),
    ("pca", "PCA", "PCA over the clip's own poses"),
    ("spline", "Spline", "Local cubic spline per joint and axis"),
    ("linear", "Linear", "Linear interpolation per joint and axis"),
]

# The last operator report (also shown in Blender's info area), for scripts and tests.
last_report = ""


def _report(op, level, message):
    global last_report
    last_report = message
    op.report({level}, message)


def _ban(op):
    try:
        import ban
        return ban
    except ImportError as e:
        _report(op, "ERROR", f"the ban Python module is not importable ({e}): install libban with BAN_PYTHON=ON")
        return None


class BAN_OT_import_motion(bpy.types.Operator, ImportHelper):
    """Import a motion-capture clip as empties with location keyframes at the observed samples"""
    bl_idname = "ban.import_motion"
    bl_label = "Import Motion (libban)"
    bl_options = {"REGISTER", "UNDO"}

    filter_glob: StringProperty(default="*.c3d;*.trc;*.csv;*.bvh;*.amc", options={"HIDDEN"})
    asf: StringProperty(name="ASF", description="Skeleton for an AMC clip (default: <subject>.asf nearby)",
                        default="", subtype="FILE_PATH")
    up_axis: EnumProperty(name="Up axis", description="The file's up axis (Blender's is Z)",
                          items=[("AUTO", "Auto", "Y for AMC, BVH, TRC and CSV; Z for C3D"),
                                 ("Y", "Y", "Y up"), ("Z", "Z", "Z up")], default="AUTO")

    def execute(self, context):
        ban = _ban(self)
        if ban is None:
            return {"CANCELLED"}
        try:
            motion = ban.read(self.filepath, asf=self.asf or None)
            parent = _clip.import_clip(context, motion, self.filepath, self.up_axis)
        except ban.Error as e:
            _report(self, "ERROR", str(e))
            return {"CANCELLED"}
        _report(self, "INFO", f"ban: imported {motion.frames} frames of {len(motion.joints)} joints "
                              f"({motion.missing} samples missing) as '{parent.name}'")
        return {"FINISHED"}


class BAN_OT_fill_gaps(bpy.types.Operator):
    """Fill the gaps of the selected empties (or of every empty of a selected clip) with libban"""
    bl_idname = "ban.fill_gaps"
    bl_label = "Fill Gaps"
    bl_options = {"REGISTER", "UNDO"}

    method: EnumProperty(name="Method", items=METHODS, default="ensemble")
    max_gap: FloatProperty(name="Max gap", description="Longer gaps (seconds) stay open; 0 = no limit",
                           default=0.0, min=0.0, soft_max=10.0, unit="TIME_ABSOLUTE")

    def invoke(self, context, event):
        self.method = context.scene.ban_method
        self.max_gap = context.scene.ban_max_gap
        return self.execute(context)

    def execute(self, context):
        targets = _clip.selected_targets(context)
        if not targets:
            _report(self, "INFO", "ban: nothing selected: select a clip's empties or its parent empty")
            return {"CANCELLED"}
        plans = [(parent, joints, _clip.read_keys(parent)) for parent, joints in targets.items()]
        if not any(_clip.has_gaps(motion, joints) for _, joints, motion in plans):
            _report(self, "INFO", "ban: the selected empties have no gaps: nothing to fill")
            return {"CANCELLED"}
        ban = _ban(self)
        if ban is None:
            return {"CANCELLED"}
        filled = open_ = samples = 0
        used = self.method
        try:
            for parent, joints, motion in plans:
                r = ban.recover(motion, method=self.method, max_gap=self.max_gap or None)
                n_filled, n_open, n_samples = _clip.insert_fills(parent, joints, r)
                filled, open_, samples, used = filled + n_filled, open_ + n_open, samples + n_samples, r.method
        except ban.Error as e:
            _report(self, "ERROR", f"ban: {e}")
            return {"CANCELLED"}
        limit = f" (longer than {self.max_gap:g} s)" if self.max_gap else ""
        _report(self, "INFO", f"ban: filled {filled} gaps ({samples} samples) with {used}; {open_} left open{limit}")
        return {"FINISHED"}


class BAN_OT_export_motion(bpy.types.Operator, ExportHelper):
    """Export a clip's empties (observed and filled keys) to C3D, TRC or CSV"""
    bl_idname = "ban.export_motion"
    bl_label = "Export Motion (libban)"

    filename_ext = ".c3d"
    filter_glob: StringProperty(default="*.c3d;*.trc;*.csv", options={"HIDDEN"})
    check_extension = False  # .c3d, .trc or .csv as typed

    def execute(self, context):
        targets = _clip.selected_targets(context)
        if len(targets) != 1:
            _report(self, "ERROR", "ban: select the empties (or parent) of exactly one clip to export")
            return {"CANCELLED"}
        ban = _ban(self)
        if ban is None:
            return {"CANCELLED"}
        parent = next(iter(targets))
        try:
            motion = _clip.read_keys(parent, for_export=True)
            ban.write(motion, self.filepath)
        except ban.Error as e:
            _report(self, "ERROR", f"ban: {e}")
            return {"CANCELLED"}
        _report(self, "INFO", f"ban: wrote {motion.frames} frames of {len(motion.joints)} joints "
                              f"({motion.missing} samples missing) to {self.filepath}")
        return {"FINISHED"}


class BAN_PT_panel(bpy.types.Panel):
    bl_label = "Gap filling (libban)"
    bl_idname = "BAN_PT_panel"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "ban"

    def draw(self, context):
        layout = self.layout
        layout.operator(BAN_OT_import_motion.bl_idname, text="Import", icon="IMPORT")
        layout.prop(context.scene, "ban_method")
        layout.prop(context.scene, "ban_max_gap")
        layout.operator(BAN_OT_fill_gaps.bl_idname, text="Fill Gaps", icon="KEYTYPE_BREAKDOWN_VEC")
        layout.operator(BAN_OT_export_motion.bl_idname, text="Export", icon="EXPORT")


_classes = (BAN_OT_import_motion, BAN_OT_fill_gaps, BAN_OT_export_motion, BAN_PT_panel)


def register():
    bpy.types.Scene.ban_method = EnumProperty(name="Method", items=METHODS, default="ensemble")
    bpy.types.Scene.ban_max_gap = FloatProperty(name="Max gap", description="Longer gaps (seconds) stay open; 0 = no limit",
                                                default=0.0, min=0.0, soft_max=10.0, unit="TIME_ABSOLUTE")
    for c in _classes:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
    del bpy.types.Scene.ban_max_gap
    del bpy.types.Scene.ban_method
