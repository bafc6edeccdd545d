"""Real-UI test of the path editor, in a Blender window under Xvfb with simulated events:

    xvfb-run -a -s "-screen 0 1600x900x24" blender --factory-startup blend_examples/column.blend \
        --enable-event-simulate --python-exit-code 1 --python ui_test.py -- --out R.json --screenshots DIR

Opens the sidebar's Shape Manifold tab (screenshot at its default width), builds and opens the path
editor through F3 menu search, opens the path editor over the 3D Viewport, clicks points
on the domain, inserts one on the curve, removes the last with Backspace, hovers (live preview; with the
solve slowed down to 2.5 s a preview, Blender's loop keeps running and the mesh catches up), finishes
with Enter and checks the stored path and that the mesh shows it; that the Path Position slider keeps
Blender running likewise; then checks that Esc restores the
path; that a click on a keyframe adds a point there, Ctrl+Z / Ctrl+Shift+Z undo and redo it inside the editor (never Blender's
global undo) and right click deletes it; that Ctrl+drag moves a keyframe; that Ctrl+Z undoes a bake in
one step; that a long bake leaves Blender running and Esc cancels it with nothing changed; and saves
screenshots. Writes R.json and exits (code 1 on a failed check).
"""

import argparse
import contextlib
import json
import pathlib
import sys
import time
import traceback

import addon_utils
import bpy
import numpy as np

args = argparse.ArgumentParser()
args.add_argument("--out", required=True)
args.add_argument("--screenshots", required=True)
args = args.parse_args(sys.argv[sys.argv.index("--") + 1:])
shots = pathlib.Path(args.screenshots)
shots.mkdir(parents=True, exist_ok=True)
result = {"steps": []}
SLOW_SOLVE_SECONDS = 2.5   # a slowed preview solve: longer than any timer gap of a responsive Blender here

addon_utils.enable("shape_manifold_addon", default_set=True, handle_error=None)
from shape_manifold_addon import blender_mesh, core, panels, path_editor, path_state  # noqa: E402


def finish(ok, error=None):
    result["ok"] = ok
    if error:
        result["error"] = error
    pathlib.Path(args.out).write_text(json.dumps(result, indent=1, default=float))
    if not ok:
        print("UI_TEST_FAILED", error)
        sys.stdout.flush()
        import os
        os._exit(1)     # quit_blender may not run from a failing timer; leave now with the error code
    print("UI_TEST_OK")
    bpy.ops.wm.quit_blender()


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = max((a for a in window.screen.areas if a.type == 'VIEW_3D'), key=lambda a: a.width * a.height)
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return window, area, region


def window_xy(region, pixel):
    return int(round(region.x + pixel[0])), int(round(region.y + pixel[1]))


def type_text(window, text, x, y):
    for char in text:
        kind = 'SPACE' if char == ' ' else char.upper()
        window.event_simulate(type=kind, value='PRESS', unicode=char, x=x, y=y)
        window.event_simulate(type=kind, value='RELEASE', x=x, y=y)


def menu_search(window, region, query):
    """F3 over the 3D Viewport, the query typed, a screenshot of the results, Enter (runs the first)."""
    x, y = window_xy(region, (region.width * 0.5, region.height * 0.5))
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    window.event_simulate(type='F3', value='PRESS', x=x, y=y)
    window.event_simulate(type='F3', value='RELEASE', x=x, y=y)
    yield 0.4
    type_text(window, query, x, y)
    yield 0.4
    bpy.ops.screen.screenshot(filepath=str(shots / f"search_{query.replace(' ', '_')}.png"))
    window.event_simulate(type='RET', value='PRESS', x=x, y=y)
    window.event_simulate(type='RET', value='RELEASE', x=x, y=y)
    yield 0.6


def steps():
    """The test, as a generator: each yield waits that many seconds for Blender to process events."""
    window, area, region = view3d()
    obj = bpy.data.objects["Column"]
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    space = area.spaces.active
    space.show_region_ui = True
    yield 0.3
    sidebar = next(r for r in area.regions if r.type == 'UI')
    if hasattr(sidebar, "active_panel_category"):       # Blender 4.1+
        sidebar.active_panel_category = "Shape Manifold"
    else:   # Ctrl+Wheel over the sidebar steps through its tabs: Item, Tool, View, Shape Manifold
        x, y = sidebar.x + sidebar.width - 10, sidebar.y + sidebar.height - 60   # over the tabs, not a field
        window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
        for _ in range(3):
            window.event_simulate(type='WHEELDOWNMOUSE', value='PRESS', x=x, y=y, ctrl=True)
            yield 0.1
    bpy.ops.screen.screenshot(filepath=str(shots / "panel_default_width.png"))
    result["sidebar_width"] = sidebar.width
    # -- F3 (menu search) finds Build, Edit Path and Bake, and runs the one chosen ---------------------
    yield from menu_search(window, region, "manifold build")
    entry = core.current_entry(obj)
    assert entry is not None, "F3 'manifold build' did not build"
    assert entry.picture_icon != 0, "no picture icon in the UI"
    yield from menu_search(window, region, "manifold edit path")
    assert path_editor.active_state() is not None, "F3 'manifold edit path' did not open the path editor"
    x, y = window_xy(region, (region.width * 0.8, region.height * 0.8))
    window.event_simulate(type='ESC', value='PRESS', x=x, y=y)
    window.event_simulate(type='ESC', value='RELEASE', x=x, y=y)
    yield 0.3
    assert path_editor.active_state() is None
    result["steps"].append("built and editor opened from F3")
    bpy.ops.screen.screenshot(filepath=str(shots / "panel_built_default_width.png"))
    # The domain picture is drawn 1:1 at the panel's width, so its labels are the size they were drawn at.
    yield 0.5
    ui_scale = bpy.context.preferences.system.ui_scale
    on_screen = sidebar.width - panels.PANEL_MARGIN_PX * ui_scale
    shown = core.current_entry(obj).picture_size
    assert abs(shown - on_screen) < core.PICTURE_SIZE_STEP, (shown, on_screen)
    x, y = sidebar.x + sidebar.width // 2, sidebar.y + sidebar.height // 2
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    for _ in range(12):    # scroll the sidebar down to the Path and Bake panels
        window.event_simulate(type='WHEELDOWNMOUSE', value='PRESS', x=x, y=y)
    yield 0.4
    bpy.ops.screen.screenshot(filepath=str(shots / "panel_path_bake_default_width.png"))
    for _ in range(12):
        window.event_simulate(type='WHEELUPMOUSE', value='PRESS', x=x, y=y)
    yield 0.3

    # -- open the path editor and click -------------------------------------------------------------
    obj.active_shape_key_index = obj.data.shape_keys.key_blocks.find("Bend Right")   # the artist's display
    obj.show_only_shape_key = False
    artists_display = (False, "Bend Right")
    with bpy.context.temp_override(window=window, area=area, region=region):
        assert bpy.ops.view3d.shape_manifold_edit_path('INVOKE_DEFAULT') == {'RUNNING_MODAL'}
    yield 0.3
    state = path_editor.active_state()
    assert state is not None, "the path editor is not running"
    assert state.rect == path_state.overlay_rect(region.width, region.height)
    key_points = entry.keyframe_points
    targets = [0.6 * key_points[0] + 0.4 * key_points[i] for i in (1, 4, 2, 3)]
    for target in targets:
        x, y = window_xy(region, state.view.to_pixels(target.reshape(1, 2))[0])
        window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
        window.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y)
        window.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x, y=y)
        yield 0.15
    assert state.spline.point_count == 4, state.spline.point_count
    window.event_simulate(type='BACK_SPACE', value='PRESS', x=x, y=y)
    window.event_simulate(type='BACK_SPACE', value='RELEASE', x=x, y=y)
    yield 0.15
    assert state.spline.point_count == 3, state.spline.point_count
    # Click on the curve halfway between the first two points: inserts a point there.
    on_curve = np.asarray(state.spline.evaluate(0.5))
    x, y = window_xy(region, state.view.to_pixels(on_curve.reshape(1, 2))[0])
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    window.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y)
    window.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x, y=y)
    yield 0.15
    assert state.spline.point_count == 4, state.spline.point_count
    expected = state.path_points().copy()
    # Hover over the domain centre: the preview key shows the shape there, alone.
    hover = key_points.mean(axis=0)
    x, y = window_xy(region, state.view.to_pixels(hover.reshape(1, 2))[0])
    for step in range(6):
        window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x + step, y=y)
    yield 0.3
    preview = obj.data.shape_keys.key_blocks.get(blender_mesh.PREVIEW_KEY)
    assert preview is not None and obj.show_only_shape_key, "no live preview while hovering"
    assert state.preview_ms is not None
    result["preview_ms"] = state.preview_ms
    shown = blender_mesh.key_positions(preview)
    basis = blender_mesh.key_positions(obj.data.shape_keys.key_blocks["Basis"])
    assert np.abs(shown - basis).max() > 1e-3, "the preview shows the Basis"
    # A file saved while the editor runs holds the artist's display and no preview key; the editor goes on.
    saved_copy = pathlib.Path(args.out).with_name("saved_while_editing.blend")
    bpy.ops.wm.save_as_mainfile(filepath=str(saved_copy), copy=True)
    yield 0.6
    with bpy.data.libraries.load(str(saved_copy)) as (_, loaded):
        loaded.objects = [obj.name]
    saved = loaded.objects[0]
    saved_display = (saved.show_only_shape_key, saved.data.shape_keys.key_blocks[saved.active_shape_key_index].name)
    saved_keys = [block.name for block in saved.data.shape_keys.key_blocks]
    assert saved_display == artists_display and blender_mesh.PREVIEW_KEY not in saved_keys, (saved_display, saved_keys)
    saved_mesh = saved.data
    bpy.data.objects.remove(saved)
    bpy.data.meshes.remove(saved_mesh)
    assert path_editor.active_state() is state and obj.show_only_shape_key, "saving ended the editor's preview"
    assert obj.data.shape_keys.key_blocks.get(blender_mesh.PREVIEW_KEY) is not None
    yield 0.2
    bpy.ops.screen.screenshot(filepath=str(shots / "path_editor.png"))
    result["steps"].append("clicked")
    yield from slow_hover_keeps_blender_responsive(window, region, state, obj, key_points)
    window.event_simulate(type='RET', value='PRESS', x=x, y=y)
    window.event_simulate(type='RET', value='RELEASE', x=x, y=y)
    yield 0.3
    assert path_editor.active_state() is None, "Enter did not finish the path editor"
    stored = np.array([tuple(p.co) for p in obj.shape_manifold.path_points])
    assert stored.shape == (4, 2) and np.abs(stored - expected).max() < 1e-5, (stored, expected)
    # The mesh keeps showing the new path (at its Path Position) alone, not the Basis, until the timeline
    # moves; then the keys' display is as it was.
    blocks = obj.data.shape_keys.key_blocks
    preview = blocks.get(blender_mesh.PREVIEW_KEY)
    assert preview is not None and obj.show_only_shape_key and blocks[obj.active_shape_key_index] == preview, \
        "Enter left the mesh at its Basis"
    built = core.current_entry(obj)
    at_position, _ = built.manifold.preview_weights(core.position_weights(obj, built)[0])
    assert np.abs(blender_mesh.key_positions(preview) - at_position).max() < 1e-5, "the mesh is not at the Path Position"
    bpy.context.scene.frame_set(bpy.context.scene.frame_current + 1)
    assert not obj.show_only_shape_key and preview.value == 0.0, "the timeline moved and the preview still shows"
    for _ in range(20):   # the timeline's removal of the preview key runs once Blender is back in its loop
        if blocks.get(blender_mesh.PREVIEW_KEY) is None:
            break
        yield 0.1
    assert blocks.get(blender_mesh.PREVIEW_KEY) is None, "the preview key stayed after the timeline moved"
    result["path"] = stored.tolist()
    result["steps"].append("finished")
    yield from slow_slider_keeps_blender_responsive(obj)
    yield from slider_preview_gives_way(obj)

    # -- Esc restores the path ---------------------------------------------------------------------
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.shape_manifold_edit_path('INVOKE_DEFAULT')
    yield 0.3
    state = path_editor.active_state()
    x, y = window_xy(region, state.view.to_pixels(key_points[1].reshape(1, 2) * 0.3)[0])
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    window.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y)
    window.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x, y=y)
    window.event_simulate(type='BACK_SPACE', value='PRESS', x=x, y=y)
    window.event_simulate(type='BACK_SPACE', value='RELEASE', x=x, y=y)
    window.event_simulate(type='BACK_SPACE', value='PRESS', x=x, y=y)
    window.event_simulate(type='BACK_SPACE', value='RELEASE', x=x, y=y)
    yield 0.2
    assert state.spline.point_count == 3
    window.event_simulate(type='ESC', value='PRESS', x=x, y=y)
    window.event_simulate(type='ESC', value='RELEASE', x=x, y=y)
    yield 0.3
    assert path_editor.active_state() is None, "Esc did not end the path editor"
    again = np.array([tuple(p.co) for p in obj.shape_manifold.path_points])
    assert np.array_equal(again, stored), "Esc did not restore the path"
    result["steps"].append("cancelled")

    # -- click on a keyframe, undo and redo inside the editor, delete a point ---------------------------
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.shape_manifold_edit_path('INVOKE_DEFAULT')
    yield 0.3
    state = path_editor.active_state()
    count = state.spline.point_count
    ticks = [item.use for item in obj.shape_manifold.keyframes]
    x, y = window_xy(region, state.view.to_pixels(state.keyframe_points[2].reshape(1, 2))[0])

    def press(kind, **modifiers):
        window.event_simulate(type=kind, value='PRESS', x=x, y=y, **modifiers)
        window.event_simulate(type=kind, value='RELEASE', x=x, y=y, **modifiers)

    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    press('LEFTMOUSE')
    yield 0.15
    assert state.spline.point_count == count + 1, "a click on a keyframe added no point"
    assert np.array_equal(state.path_points()[-1], state.keyframe_points[2]), "the point is not on the keyframe"
    press('Z', ctrl=True)
    yield 0.15
    assert state.spline.point_count == count, "Ctrl+Z did not undo the point"
    press('Z', ctrl=True, shift=True)
    yield 0.15
    assert state.spline.point_count == count + 1, "Ctrl+Shift+Z did not redo the point"
    press('RIGHTMOUSE')
    yield 0.15
    assert state.spline.point_count == count and path_editor.active_state() is state, "right click did not delete"
    # Ctrl+Z with the cursor away from the overlay: still the editor's, never Blender's global undo.
    x, y = window_xy(region, (region.width * 0.8, region.height * 0.8))
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    press('Z', ctrl=True)
    press('Z', ctrl=True)
    yield 0.3
    assert path_editor.active_state() is state, "the editor stopped"
    assert [item.use for item in obj.shape_manifold.keyframes] == ticks, "global undo ran under the editor"
    bpy.ops.screen.screenshot(filepath=str(shots / "path_editor_undo.png"))
    press('ESC')
    yield 0.3
    assert path_editor.active_state() is None
    assert np.array_equal(np.array([tuple(p.co) for p in obj.shape_manifold.path_points]), stored)
    result["steps"].append("keyframe click, undo, redo, delete")

    # -- Ctrl+dragging a keyframe moves its place in the layout and rebuilds -----------------------------
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.shape_manifold_edit_path('INVOKE_DEFAULT')
    yield 0.3
    state = path_editor.active_state()
    name = state.names[3]
    start_pixel = state.view.to_pixels(state.keyframe_points[3].reshape(1, 2))[0]
    x, y = window_xy(region, start_pixel)
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    window.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y, ctrl=True)
    for step in range(1, 6):
        window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x - 5 * step, y=y + 3 * step, ctrl=True)
    window.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x - 25, y=y + 15, ctrl=True)
    yield 0.4
    target = state.view.to_domain(np.array([[x - 25 - region.x, y + 15 - region.y]], dtype=float))[0]
    window.event_simulate(type='RET', value='PRESS', x=x, y=y)
    window.event_simulate(type='RET', value='RELEASE', x=x, y=y)
    yield 0.3
    item = obj.shape_manifold.keyframes[name]
    assert item.override, f"dragging {name} did not place it by hand"
    assert np.abs(np.array(item.point) - target).max() < 1e-5, (tuple(item.point), target)
    entry = core.current_entry(obj)
    assert entry is not None and np.abs(entry.keyframe_points[3] - target).max() < 1e-5, "no rebuild"
    result["steps"].append("keyframe moved")

    # -- a bake run from F3 (from an event, as a click on Bake is), then one Ctrl+Z ----------------------
    # Operators called from Python push no undo step; one run by the window manager from an event does.
    obj.shape_manifold.frame_count = 12
    yield from menu_search(window, region, "manifold bake")
    for _ in range(100):   # solved in the background: wait until it is written
        yield 0.2
        if len(obj.shape_manifold.bake_keys) == 12:
            break
    assert len([b for b in obj.data.shape_keys.key_blocks if b.name.startswith("SM_bake_")]) == 12
    bpy.context.scene.frame_set(6)
    yield 0.3
    bpy.ops.screen.screenshot(filepath=str(shots / "baked_panel.png"))
    x, y = window_xy(region, (region.width * 0.7, region.height * 0.5))
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    window.event_simulate(type='Z', value='PRESS', x=x, y=y, ctrl=True)
    window.event_simulate(type='Z', value='RELEASE', x=x, y=y, ctrl=True)
    yield 0.5
    obj = bpy.data.objects["Column"]
    remaining = [b.name for b in obj.data.shape_keys.key_blocks if b.name.startswith("SM_bake_")]
    assert not remaining, f"one undo left {len(remaining)} bake keys"
    assert len(obj.shape_manifold.path_points) == 4, "one undo went past the bake"
    assert obj.shape_manifold.keyframes[name].override, "one undo went past the bake"
    result["steps"].append("undone")

    # -- a long bake keeps Blender responsive and Esc cancels it with nothing changed -------------------
    # A key bound to the operator stands in for the panel button.
    keymap = bpy.context.window_manager.keyconfigs.addon.keymaps.new(name="3D View", space_type='VIEW_3D')
    keymap.keymap_items.new("object.shape_manifold_bake", 'F5', 'PRESS')
    yield 0.2
    obj.shape_manifold.frame_count = 2000
    obj.shape_manifold.reconstruction = 'ACCURATE'
    keys_before = [b.name for b in obj.data.shape_keys.key_blocks]
    from shape_manifold_addon import bake_job
    with slowed("solve_bake"):   # every frame takes seconds, as an accurate frame of a large mesh does
        window.event_simulate(type='F5', value='PRESS', x=x, y=y)
        window.event_simulate(type='F5', value='RELEASE', x=x, y=y)
        for _ in range(50):   # until the frames are being solved in the background
            yield 0.1
            if bake_job.running_jobs():
                break
        assert bake_job.running_jobs(), "no bake is running"
        with timer_ticks() as ticks:
            for _ in range(12):    # at least 3 s, and until 3 ticks (another job on the machine slows redraws down)
                yield 0.5
                if len(ticks) >= 3 and time.perf_counter() - ticks[0] >= 3.0:
                    break
        assert bake_job.running_jobs(), "the bake finished too soon"
        assert obj.shape_manifold.baked_count == 0 and not obj.shape_manifold.bake_keys
        # Bake pressed again while one runs is refused: one bake an object at a time.
        window.event_simulate(type='F5', value='PRESS', x=x, y=y)
        window.event_simulate(type='F5', value='RELEASE', x=x, y=y)
        yield 0.3
        assert len(bake_job.running_jobs()) == 1, f"{len(bake_job.running_jobs())} bakes of one object run at once"
        gaps = np.diff(ticks)
        result["tick_gaps"] = gaps.tolist()
        # A bake that blocked the interface would run no timer until it ends (minutes); here Blender's loop keeps
        # going, at the pace of its software-GL redraws under Xvfb (0.3 to 0.7 s with both cores busy).
        assert len(ticks) >= 3 and gaps.max() < 2.0, f"timer gaps {gaps.round(2).tolist()} while baking"
        result["ticks_while_baking"] = len(ticks)
        bpy.ops.screen.screenshot(filepath=str(shots / "baking.png"))
        # Esc returns at once, without waiting for the frame being solved, whose thread then stops. Pressed
        # just as a frame begins, when waiting for it would stop Blender's loop for SLOW_SOLVE_SECONDS.
        with timer_ticks() as ticks:
            job = bake_job.running_jobs()[0]
            solved = job.done
            while job.done == solved or not ticks:
                yield 0.02
            window.event_simulate(type='ESC', value='PRESS', x=x, y=y)
            window.event_simulate(type='ESC', value='RELEASE', x=x, y=y)
            for _ in range(5):
                yield 0.5
    gaps = np.diff(ticks)
    assert len(ticks) >= 3 and gaps.max() < 0.8 * SLOW_SOLVE_SECONDS, f"timer gaps {gaps.round(2).tolist()} after Esc"
    for _ in range(40):
        if not bake_job.running_jobs():
            break
        yield 0.25
    assert not bake_job.running_jobs(), "Esc did not stop the bake"
    assert [b.name for b in obj.data.shape_keys.key_blocks] == keys_before, "a cancelled bake changed the keys"
    assert obj.shape_manifold.baked_count == 0 and not obj.shape_manifold.bake_keys
    result["steps"].append("long bake responsive, cancelled")
    finish(True)


@contextlib.contextmanager
def slowed(solve_name):
    """core.<solve_name> takes SLOW_SOLVE_SECONDS more a call (standing in for a mesh of 100k vertices)
    meanwhile."""
    real = getattr(core, solve_name)

    def slow(*arguments):
        time.sleep(SLOW_SOLVE_SECONDS)
        return real(*arguments)

    setattr(core, solve_name, slow)
    try:
        yield
    finally:
        setattr(core, solve_name, real)


@contextlib.contextmanager
def timer_ticks():
    """The times at which a 0.05 s timer ran meanwhile: a list that grows while Blender's loop runs."""
    ticks, ticking = [], [True]
    bpy.app.timers.register(lambda: ticks.append(time.perf_counter()) or (0.05 if ticking[0] else None))
    try:
        yield ticks
    finally:
        ticking[0] = False


def until_previewed(obj, expected, ticks, what):
    """Waits (at most 15 s) until the preview key shows expected; asserts that Blender's timers ran
    throughout (a preview solved in Blender's thread would stop them for SLOW_SOLVE_SECONDS at every
    request; software-GL redraws under Xvfb take up to about a second on a busy machine)."""
    def error():
        block = obj.data.shape_keys.key_blocks.get(blender_mesh.PREVIEW_KEY)   # none until the first preview
        return np.inf if block is None else np.abs(blender_mesh.key_positions(block) - expected).max()
    for _ in range(60):
        yield 0.25
        if error() < 1e-5:
            break
    assert error() < 1e-5, f"the mesh does not show the {what}"
    gaps = np.diff(ticks)
    result[f"tick_gaps, {what}"] = gaps.round(3).tolist()
    # The timer must have run over at least one slowed solve, however slowly software GL redraws, and never
    # stopped for one.
    covered = len(ticks) >= 3 and ticks[-1] - ticks[0] >= SLOW_SOLVE_SECONDS
    assert covered and gaps.max() < 0.8 * SLOW_SOLVE_SECONDS, f"timer gaps {gaps.round(2).tolist()} while previewing the {what}"


def slow_hover_keeps_blender_responsive(window, region, state, obj, key_points):
    """Hovering while each preview is slow: the mesh then shows the shape at the last point hovered."""
    with slowed("solve_preview"), timer_ticks() as ticks:
        target = 0.5 * (key_points[0] + key_points.mean(axis=0))
        x, y = window_xy(region, state.view.to_pixels(target.reshape(1, 2))[0])
        for step in range(4):
            window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x + step, y=y)
            yield 0.1
        expected, _ = core.current_entry(obj).manifold.preview(np.array(state.hover, dtype=np.float64))
        yield from until_previewed(obj, expected, ticks, "last point hovered")
    result["steps"].append("slow preview responsive")


def slow_slider_keeps_blender_responsive(obj):
    """Dragging the Path Position slider while each preview is slow: the mesh then shows the last position."""
    with slowed("solve_position_preview"), timer_ticks() as ticks:
        for position in (0.2, 0.25, 0.3, 0.35):
            obj.shape_manifold.path_position = position
            yield 0.1
        entry = core.current_entry(obj)
        expected, _ = entry.manifold.preview_weights(core.position_weights(obj, entry)[0])
        yield from until_previewed(obj, expected, ticks, "last path position")
    result["steps"].append("slow slider responsive")


def slider_preview_gives_way(obj):
    """A Path Position preview still being solved (slowly) when Quality changes and a bake is written: the
    change waits for it, and it does not bring back the preview key that the bake removed."""
    from shape_manifold_addon import api, baking
    settings = obj.shape_manifold
    with slowed("solve_position_preview"):
        settings.path_position = 0.6
        settings.reconstruction = 'FAST'   # the same manifold with another solver, while the preview solves
        core.build(obj)
        api.bake(obj)
        assert baking.preview_block(obj) is None, "the bake left the preview key"
        yield SLOW_SOLVE_SECONDS + 1.0   # the slowed preview has finished meanwhile
        assert baking.preview_block(obj) is None, "a slider preview solved before the bake brought its key back"
    assert settings.baked_count > 0
    api.clear_bake(obj)
    settings.reconstruction = 'AUTO'
    result["steps"].append("slider preview gives way")


def runner(generator):
    def tick():
        try:
            return next(generator)
        except StopIteration:
            return None
        except Exception:
            finish(False, traceback.format_exc())
            return None
    return tick


bpy.app.timers.register(runner(steps()), first_interval=1.0)
