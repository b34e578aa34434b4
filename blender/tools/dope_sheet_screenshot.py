"""A real screenshot of Blender's Dope Sheet after bpy.ops.ban.fill_gaps, for the docs.

Blender in background mode (-b) draws no UI, so this runs in two steps: a background Blender
imports and fills the clip through the add-on and saves the scene; then the normal UI opens that
file on a virtual X display (Debian's xvfb, Mesa's software OpenGL; a file given on the command
line also keeps the splash screen away) and saves a screenshot:

  export BLENDER_USER_SCRIPTS=<dir with addons/ban_blender>
  blender -b --factory-startup --python dope_sheet_screenshot.py -- prepare \
    --ban-python <build>/python --data <BAN_DATA_DIR> --work <tmp>
  xvfb-run -s "-screen 0 1600x1000x24" blender --factory-startup --window-geometry 0 0 1600 1000 \
    <tmp>/filled.blend --python dope_sheet_screenshot.py -- shoot --png <out.png>

The clip and damage are the headless test's (tests/blender/test_ban_blender.py): CMU 09_01 cut
with random:0.4 (seed 7) and a 1 s gap on rtibia, filled with the ensemble, max gap 0.75 s."""

import argparse
import os
import sys

import bpy

args = argparse.ArgumentParser()
args.add_argument("stage", choices=["prepare", "shoot"])
for a in ("--ban-python", "--data", "--work", "--png"):
    args.add_argument(a)
opts = args.parse_args(sys.argv[sys.argv.index("--") + 1:])


def prepare():
    sys.path.insert(0, opts.ban_python)
    import ban
    root = os.path.join(opts.data, "cmu")
    truth = ban.read(os.path.join(root, "running", "09_01.amc"), asf=os.path.join(root, "asf", "09.asf")).to_units("mm")
    damaged = ban.corrupt(ban.corrupt(truth, "random:0.4", seed=7), "long-gap:1.0:rtibia", seed=2)
    path = os.path.join(opts.work, "09_01-damaged.c3d")
    ban.write(damaged, path)
    bpy.ops.preferences.addon_enable(module="ban_blender")
    for obj in list(bpy.data.objects):  # the factory scene's cube, camera and light
        bpy.data.objects.remove(obj)
    bpy.ops.ban.import_motion(filepath=path, up_axis="Y")
    parent = next(o for o in bpy.data.objects if o.get("ban_clip"))
    parent.select_set(True)
    bpy.context.view_layer.objects.active = parent
    bpy.ops.ban.fill_gaps(method="ensemble", max_gap=0.75)
    print("fill:", sys.modules["ban_blender"].last_report)
    for child in parent.children:
        child.select_set(True)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(opts.work, "filled.blend"))


def dope_sheet():
    window = bpy.context.window_manager.windows[0]
    areas = sorted(window.screen.areas, key=lambda a: a.width * a.height, reverse=True)
    area = areas[0]
    area.type = "DOPESHEET_EDITOR"
    area.spaces.active.mode = "DOPESHEET"
    return window, area


def shoot():
    window, area = dope_sheet()
    region = next(r for r in area.regions if r.type == "WINDOW")
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.anim.channels_collapse(all=True)  # one row per empty...
    area.spaces.active.dopesheet.show_expanded_summary = True  # ...under an open summary
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.action.select_all(action="DESELECT")  # unselected keys show their type's colour
        bpy.ops.action.view_all()
    bpy.app.timers.register(lambda: save(window, area), first_interval=1.0)
    return None


def save(window, area):
    with bpy.context.temp_override(window=window, area=area):
        bpy.ops.screen.screenshot_area(filepath=opts.png)
    print("wrote", opts.png)
    bpy.ops.wm.quit_blender()
    return None


if opts.stage == "prepare":
    prepare()
else:
    bpy.app.timers.register(shoot, first_interval=1.0)
