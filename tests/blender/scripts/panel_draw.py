"""Headless checks of what normally needs a window: every panel's draw() runs against a recording
layout (before and after a build, and with the native module missing when --expect-missing), and the
path editor's logic (path_state) edits a path from pixel events as the modal operator feeds them.

    blender -b --factory-startup --python-exit-code 1 --python panel_draw.py -- --out R.json [--expect-missing]
"""

import pathlib
import sys
import types

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--expect-missing", {"action": "store_true"}))
common.enable_addon()
from shape_manifold_addon import native, panels  # noqa: E402


class Recorder:
    """Stands in for a UILayout: records every call and returns itself for sub-layouts."""

    def __init__(self, calls=None):
        self.calls = [] if calls is None else calls

    def __getattr__(self, name):
        def call(*positional, **keywords):
            self.calls.append((name, positional, keywords))
            return self
        return call

    def __setattr__(self, name, value):
        if name == "calls":
            object.__setattr__(self, name, value)


def draw_all(obj, kinds=("label",)):
    """Draws every panel whose poll passes; returns the texts of their labels (or of the calls `kinds`)."""
    context = types.SimpleNamespace(active_object=obj, region=types.SimpleNamespace(width=320),
                                    preferences=bpy.context.preferences, scene=bpy.context.scene)
    labels = []
    for cls in panels.classes:
        if not issubclass(cls, bpy.types.Panel):
            continue
        if hasattr(cls, "poll") and cls.__dict__.get("poll") is not None or hasattr(cls, "poll"):
            try:
                if not cls.poll(context):
                    continue
            except AttributeError:
                pass
        layout = Recorder()
        cls.draw(types.SimpleNamespace(layout=layout), context)
        labels += [k.get("text", "") for name, _, k in layout.calls if name in kinds]
    return labels


obj = common.new_example("column")
if args.expect_missing:
    ok, message = native.status()
    assert not ok, "the native module loaded although it was removed"
    labels = draw_all(obj)
    assert "The native module could not be loaded" in labels, labels
    try:
        bpy.ops.object.shape_manifold_build()
    except RuntimeError as error:
        assert "not available" in str(error), str(error)
    else:
        raise AssertionError("build succeeded without the native module")
    common.write_result(args.out, message=message, labels=labels)
    print("NATIVE_MISSING_OK")
    raise SystemExit(0)

from shape_manifold_addon import core, path_state  # noqa: E402

# The bundled package is the add-on's own subpackage: it takes no global name another add-on could use.
assert native.module().__name__ == "shape_manifold_addon.lib.shape_manifold", native.module().__name__
assert "shape_manifold" not in sys.modules

# Every operator an artist needs is in Object > Animation > Shape Manifold, so menu search (F3) finds it.
menu = bpy.types.VIEW3D_MT_shape_manifold
assert panels.draw_in_object_animation_menu in bpy.types.VIEW3D_MT_object_animation._dyn_ui_initialize()
recorded = Recorder()
menu.draw(types.SimpleNamespace(layout=recorded, OPERATORS=menu.OPERATORS), bpy.context)
assert [call[1][0] for call in recorded.calls if call[0] == "operator"] == list(menu.OPERATORS)
for idname in menu.OPERATORS:
    assert hasattr(getattr(bpy.ops, idname.split(".")[0]), idname.split(".")[1]), idname
# Script-facing arguments stay out of the Adjust Last Operation panel.
for operator, names in ((bpy.ops.object.shape_manifold_build, ("object_name", "force")),
                        (bpy.ops.object.shape_manifold_bake, ("object_name",)),
                        (bpy.ops.view3d.shape_manifold_edit_path, ("object_name",))):
    properties = operator.get_rna_type().properties
    assert all(properties[name].is_hidden and properties[name].is_skip_save for name in names), operator.idname()
labels_before = draw_all(obj)
assert "Build to see the domain" in labels_before, labels_before
entry = core.build(obj)
core.path_through_keyframes(obj, ["Basis", "Bend Left", "S Curve"])
labels_after = draw_all(obj)
assert "Build to see the domain" not in labels_after and "Through 3 keyframes" in labels_after, labels_after
# At Key Frames: each key's frame, the range running from the first key's frame to the last's.
obj.shape_manifold.frame_mode = 'KEY_FRAMES'
core.set_key_frames(obj, [3, 5, 12])
assert "Frames 3 .. 12" in draw_all(obj)
# A key renamed since the path was made shows its frame under its new name.
obj.data.shape_keys.key_blocks["Bend Left"].name = "Lean Left"
key_frame_texts = draw_all(obj, kinds=("prop",))
assert "Lean Left" in key_frame_texts and "Bend Left" not in key_frame_texts, key_frame_texts
obj.data.shape_keys.key_blocks["Lean Left"].name = "Bend Left"
timed_path = core.path_array(obj)
core.set_path(obj, timed_path[::-1])   # a free path: no keys to time, said in the panel and by a bake
assert "Use Through Keyframes to time its keys" in draw_all(obj)
try:
    core.plan_bake(obj)
    raise AssertionError("a bake At Key Frames of a free path was planned")
except core.UserError as error:
    assert "this path is a free one" in str(error), str(error)
core.path_through_keyframes(obj, ["Basis", "Bend Left", "S Curve"])
obj.shape_manifold.frame_mode = 'COUNT'
preview = core.picture_preview(obj)
assert preview is not None and tuple(preview.image_size) == (core.PICTURE_SIZE, core.PICTURE_SIZE), "no picture"
rgba = core.render_picture(obj, 128)
assert rgba.shape == (128, 128, 4) and rgba[..., :3].std() > 0.05

# The path editor's logic, fed pixels as the modal operator would.
sm = native.module()
state = path_state.EditorState(sm.InterpolatingSpline(None, closed=False), entry.keyframe_points, entry.names,
                               entry.outline, entry.tessellation_points, entry.tessellation_triangles,
                               entry.control_triangles, path_state.overlay_rect(1200, 800))
view = state.view
centre = view.to_pixels(entry.outline.mean(axis=0).reshape(1, 2))[0]
assert state.press((5.0, 5.0)) is None, "a click outside the overlay was taken"
# Three clicks between keyframes add three points.
targets = [entry.keyframe_points[0] * 0.5 + entry.keyframe_points[i] * 0.5 for i in (1, 3, 2)]
for target in targets:
    pixel = view.to_pixels(target.reshape(1, 2))[0]
    assert state.press(pixel) == 'add'
    assert state.release(pixel) is None
assert state.spline.point_count == 3
assert np.abs(state.path_points() - np.array(targets)).max() < 1e-9
# A click on the curve between the first two points inserts one there.
on_curve = view.to_pixels(np.asarray(state.spline.evaluate(0.5)).reshape(1, 2))[0]
assert state.press(on_curve + 1.0) == 'insert'
state.release(on_curve)
assert state.spline.point_count == 4
# Dragging a point moves it.
grab = view.to_pixels(state.path_points()[3].reshape(1, 2))[0]
assert state.press(grab) == 'grab_path'
assert state.move(grab + (20.0, -10.0)) == 'drag_path'
state.release(grab + (20.0, -10.0))
assert np.abs(view.to_pixels(state.path_points()[3].reshape(1, 2))[0] - (grab + (20.0, -10.0))).max() < 1e-6
# Hovering gives a domain point for the live preview.
assert state.move(centre) == 'hover' and state.hover is not None
report = core.preview_at(obj, state.hover, entry)
assert obj.data.shape_keys.key_blocks.get("Shape Manifold Preview") is not None
# Backspace removes the last point, C closes.
assert state.remove_last() and state.spline.point_count == 3
assert state.toggle_closed() and state.spline.closed and state.spline.point_count == 3
# Dragging a keyframe reports its new place; moving it rebuilds with an override.
keyframe = view.to_pixels(entry.keyframe_points[4].reshape(1, 2))[0]
# A plain click on a keyframe adds a path point exactly there; undo and redo step through the edits.
points_before = state.path_points().copy()
assert state.press(keyframe) == 'add_keyframe' and state.release(keyframe) is None
assert np.array_equal(state.path_points()[-1], entry.keyframe_points[4])
assert state.undo() and np.array_equal(state.path_points(), points_before)
assert state.redo() and np.array_equal(state.path_points()[-1], entry.keyframe_points[4])
assert not state.redo()
# Right click (or X) deletes the point under the cursor, and that too can be undone.
assert state.delete_at(keyframe) and np.array_equal(state.path_points(), points_before)
corner = np.array(state.rect[:2]) + 2.0   # inside the overlay, on no path point
assert state.hit(corner)[0] != 'path' and not state.delete_at(corner)
assert state.undo() and state.spline.point_count == len(points_before) + 1
assert state.undo() and np.array_equal(state.path_points(), points_before)
# Ctrl+drag moves a keyframe.
assert state.press(keyframe, move_keyframe=True) == 'grab_keyframe'
state.move(keyframe + (-15.0, 12.0))
moved = state.release(keyframe + (-15.0, 12.0))
assert moved[0] == 'keyframe_moved' and moved[1] == 4
rebuilt = core.move_keyframe_point(obj, entry.names[4], moved[2])
assert np.abs(rebuilt.keyframe_points[4] - moved[2]).max() < 1e-6, (rebuilt.keyframe_points[4], moved[2])
assert obj.shape_manifold.keyframes[entry.names[4]].override
assert np.abs(rebuilt.keyframe_points[:4] - entry.keyframe_points[:4]).max() < 1e-9
# What the overlay would draw.
triangles, labels = state.draw_lists()
assert all(v.ndim == 2 and v.shape[1] == 2 and len(v) % 3 == 0 for _, v in triangles)
assert [text for _, _, text in labels] == entry.names
assert "Backspace" in state.header_text()
# Opened on a path through keyframes in order, the editor draws that path, which never leaves the domain
# (its frames blend keys), not the spline through the keys' points, which here would; an edit makes it one.
outside = np.array([[0.0, 0.0], [5.0, 5.0], [0.0, 1.0]]) + entry.outline.max(axis=0)
through = path_state.EditorState(sm.InterpolatingSpline(outside, closed=False), entry.keyframe_points, entry.names,
                                 entry.outline, entry.tessellation_points, entry.tessellation_triangles,
                                 entry.control_triangles, path_state.overlay_rect(1200, 800),
                                 sequence_curve=entry.keyframe_points[[0, 1, 2]])
assert through.through_keyframes() and not through.leaves_domain() and "LEAVES" not in through.header_text()
assert np.array_equal(through.curve(), entry.keyframe_points[[0, 1, 2]])
add_here = through.view.to_pixels(targets[0].reshape(1, 2))[0]
assert through.press(add_here) == 'add' and through.release(add_here) is None
assert not through.through_keyframes() and through.leaves_domain() and "LEAVES" in through.header_text()
core.reset_layout(obj)
assert not any(k.override for k in obj.shape_manifold.keyframes)
# Every layout method with both interpolations builds, and the panel picture follows.
from shape_manifold_addon import api  # noqa: E402
layouts = {}
for method in ('LLE', 'ISOMAP', 'LTSA'):
    for interpolation in ('EXACT', 'PROGRESSIVE'):
        points = api.build(obj, layout_method=method, interpolation=interpolation, neighbours=3)
        layouts[f"{method} {interpolation}"] = points
        assert core.current_entry(obj) is not None and len(points) == 5
# Keyframe Order: the keys on a circle in the order of the path through them.
order = [entry.names[i] for i in (2, 0, 4, 1, 3)]
api.build(obj, layout_method='SEQUENCE')
api.path_through_keyframes(obj, order, closed=True)
circle = np.array([api.keyframe_points(obj)[name] for name in order])
angles = np.unwrap(np.arctan2(circle[:, 1], circle[:, 0]))
assert np.allclose(np.diff(angles), 2 * np.pi / 5) and np.allclose(np.linalg.norm(circle, axis=1), 1.0), circle
assert np.abs(core.path_array(obj) - circle).max() < 1e-6   # (float32 settings) the path sits on the keys' new places
api.build(obj, layout_method='LLE', interpolation='EXACT', neighbours=0)

# A bar twisted in six steps: its raw layout's domain folds, and the panel says so; relaxed, it does not.
import math  # noqa: E402
bar_positions, bar_polygons, _ = common.make_examples.twisted_bar(segments=12)
twists = {f"Twist {d}": common.make_examples.twist(bar_positions, math.radians(d)) for d in (60, 120, 180, 240, 300)}
bar = common.make_examples.make_object("Six Twists", bar_positions, bar_polygons, twists)
api.build(bar, relax_layout=False)
fold_labels = " ".join(draw_all(bar))
assert "folds over itself" in fold_labels, fold_labels
assert core.fold_warning(core.current_entry(bar)) is not None
api.build(bar, relax_layout=True)
assert "folds over itself" not in " ".join(draw_all(bar))
assert core.fold_warning(core.current_entry(bar)) is None
# A free path that leaves the domain is pointed out; a path through keyframes is not (it never uses the domain).
api.set_path(bar, [(0.0, 0.0), (50.0, 50.0)])
assert "outside the domain" in " ".join(draw_all(bar))
import warnings  # noqa: E402
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    api.bake(bar, frame_count=6, reconstruction='FAST')
assert any("outside the domain" in str(w.message) for w in caught), [str(w.message) for w in caught]
api.path_through_keyframes(bar)
assert "outside the domain" not in " ".join(draw_all(bar))
common.write_result(args.out, labels=labels_after, points=state.path_points().tolist())
print("PANEL_AND_PATH_STATE_OK")
