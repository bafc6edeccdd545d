"""Each bad input makes the operators report an error (a RuntimeError in a script: Blender raises the
operator's error report) and change nothing.

    blender -b --factory-startup --python-exit-code 1 --python bad_input.py -- --out R.json
"""

import pathlib
import sys
import warnings

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments()
common.enable_addon()
from shape_manifold_addon import api  # noqa: E402

OPERATORS = ("shape_manifold_build", "shape_manifold_bake", "shape_manifold_path_through_keyframes",
             "shape_manifold_preview")
messages = {}


def expect_error(case, obj, needle, operators=OPERATORS, check_api=True):
    """Every operator in `operators` fails on obj with a message containing `needle`; obj is unchanged."""
    bpy.context.view_layer.objects.active = obj
    before = common.snapshot(obj)
    for name in operators:
        try:
            getattr(bpy.ops.object, name)()
        except RuntimeError as error:
            text = str(error)
        else:
            raise AssertionError(f"{case}: {name} succeeded")
        assert needle.lower() in text.lower(), f"{case}: {name} said {text!r}, expected {needle!r}"
        messages.setdefault(case, text.replace("Error: ", "").strip())
    after = common.snapshot(bpy.data.objects[before["name"]])
    assert after == before, f"{case}: the object changed"
    # The Python API raises the same message.
    if check_api and obj.type == 'MESH':
        try:
            api.build(obj)
        except api.ShapeManifoldError as error:
            assert needle.lower() in str(error).lower(), (case, str(error))
        else:
            raise AssertionError(f"{case}: api.build succeeded")


obj = common.new_example("column")
scene = bpy.context.scene

# Not a mesh: the camera.
expect_error("not a mesh", scene.camera, "not a mesh")

# No shape keys.
plain = common.make_examples.make_object("Plain", *common.make_examples.column()[:2], {})
plain.shape_key_clear()
expect_error("no shape keys", plain, "no shape keys")

# Fewer than 3 keyframes: two chosen out of five, and a mesh with only two shape keys.
bpy.context.view_layer.objects.active = obj
assert bpy.ops.object.shape_manifold_sync_keys() == {'FINISHED'}
for item in obj.shape_manifold.keyframes:
    item.use = item.name in ("Basis", "Bend Left")
expect_error("fewer than 3 keyframes", obj, "at least 3")
for item in obj.shape_manifold.keyframes:
    item.use = True
positions, polygons, poses = common.make_examples.column()
two = common.make_examples.make_object("Two Keys", positions, polygons, {"Bend Left": poses["Bend Left"]})
expect_error("only two shape keys", two, "at least 3")

# Edit Mode.
bpy.context.view_layer.objects.active = obj
bpy.ops.object.mode_set(mode='EDIT')
expect_error("edit mode", obj, "Edit Mode")
bpy.ops.object.mode_set(mode='OBJECT')

# Copies of keys leave two different shapes: a copy is the same keyframe.
copy = common.make_examples.make_object("Copies", positions, polygons,
                                         {"Bend Left": poses["Bend Left"], "Bend Left Again": poses["Bend Left"]})
expect_error("copies leave two shapes", copy, "2 different shape(s)")
# Two keyframes dragged onto one domain point: the core finds it, and the message names the shape keys.
from shape_manifold_addon import core  # noqa: E402
api.build(obj)
points = api.keyframe_points(obj)
try:
    core.move_keyframe_point(obj, "Bend Left", points["S Curve"])
except core.UserError as error:
    assert "'Bend Left' and 'S Curve'" in str(error) or "'S Curve' and 'Bend Left'" in str(error), str(error)
    messages["keyframes on one point"] = str(error)
assert not obj.shape_manifold.keyframes["Bend Left"].override, "a refused point was kept"

# Degenerate meshes: no faces; an edge of zero length.
loose = bpy.data.meshes.new("Loose")
loose.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], [(0, 1), (1, 2)], [])
loose_obj = bpy.data.objects.new("Loose", loose)
scene.collection.objects.link(loose_obj)
loose_obj.shape_key_add(name="Basis")
for index in range(3):
    block = loose_obj.shape_key_add(name=f"Pose {index}")
    block.data.foreach_set("co", (np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], np.float32)
                                  * (1.0 + 0.1 * (index + 1))).ravel())
expect_error("no faces", loose_obj, "no faces")
squashed = positions.copy()
squashed[1] = squashed[0]                      # two neighbouring vertices of the bottom ring coincide
flat = common.make_examples.make_object("Squashed", squashed, polygons,
                                         {"Bend Left": poses["Bend Left"], "S Curve": poses["S Curve"]})
expect_error("zero-length edge", flat, "zero length")
# A vertex on no face builds, and is said, as the command line says it.
lonely = {name: np.vstack([pose, [5.0, 5.0, 5.0]]) for name, pose in poses.items()}
loose_vertex = common.make_examples.make_object("Loose Vertex", np.vstack([positions, [5.0, 5.0, 5.0]]), polygons,
                                                {"Bend Left": lonely["Bend Left"], "S Curve": lonely["S Curve"]})
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    api.build(loose_vertex)
assert any("1 vertex(es) on no face" in str(w.message) for w in caught), [str(w.message) for w in caught]
# Doubled neighbours that every keyframe keeps together are no problem: they move as one.
doubled = {name: pose.copy() for name, pose in poses.items()}
for pose in [squashed, *doubled.values()]:
    pose[1] = pose[0]
kept = common.make_examples.make_object("Doubled", squashed, polygons,
                                         {"Bend Left": doubled["Bend Left"], "S Curve": doubled["S Curve"]})
api.build(kept)
middle = np.mean(list(api.keyframe_points(kept).values()), axis=0)
frame = api.sample(kept, [middle])[0]
assert np.array_equal(frame[0], frame[1]), "the doubled vertices parted"

# Bake without a path, and a PC2 bake to a relative path in an unsaved file.
bpy.context.view_layer.objects.active = obj
expect_error("no path", obj, "Path Through Keyframes", operators=("shape_manifold_bake", "shape_manifold_preview"),
             check_api=False)
# A path through a shape key that is not ticked, or that does not exist, says which and what to do.
chosen = core.chosen_keyframes(obj)
# Fewer than 3 keyframes are refused when given, not at the next build, and leave the ticks as they were.
for too_few in (chosen[:2], [chosen[0], chosen[0], chosen[1]]):
    try:
        api.set_keyframes(obj, too_few)
    except api.ShapeManifoldError as error:
        assert "choose at least 3" in str(error) and repr(chosen[1]) in str(error), str(error)
        messages.setdefault("two keyframes given", str(error))
    else:
        raise AssertionError(f"set_keyframes({too_few}) was accepted")
    assert core.chosen_keyframes(obj) == chosen, core.chosen_keyframes(obj)
api.set_keyframes(obj, chosen[:-1])
for case, visit, needle in (("path through an unticked key", chosen[-1], "tick it in the keyframe list"),
                            ("path through no shape key", "No Such Key", "no shape key of")):
    try:
        api.path_through_keyframes(obj, chosen[:2] + [visit])
    except api.ShapeManifoldError as error:
        assert needle in str(error) and repr(visit) in str(error), str(error)
        messages.setdefault(case, str(error))
    else:
        raise AssertionError(f"a path through {visit!r} was accepted")
api.set_keyframes(obj, chosen)
api.path_through_keyframes(obj)
obj.shape_manifold.output = 'PC2'
expect_error("pc2 unsaved", obj, "has not been saved", operators=("shape_manifold_bake",), check_api=False)
obj.shape_manifold.output = 'SHAPE_KEYS'

# The scene's range as the bake's, one frame long.
scene.frame_start = scene.frame_end = 10
obj.shape_manifold.frame_range = 'SCENE'
expect_error("one-frame scene range", obj, "fewer than the 2 frames", operators=("shape_manifold_bake",),
             check_api=False)
obj.shape_manifold.frame_range = 'CUSTOM'
scene.frame_start, scene.frame_end = 1, 250

# A bake starting before frame 0 fits the scene's range as far as Blender lets it, and says so.
from shape_manifold_addon import core  # noqa: E402
said = core.fit_scene_range(scene, -24, 25)
assert (scene.frame_start, scene.frame_end) == (0, 0) and "frames -24 .. -1 of the bake lie before it" in said, said
scene.frame_start, scene.frame_end = 1, 250
said = core.fit_scene_range(scene, -30, 5)   # wholly before frame 0: the artist's range stays
assert (scene.frame_start, scene.frame_end) == (1, 250) and "left at 1 .. 250" in said, said

# After all that, the example still bakes.
assert bpy.ops.object.shape_manifold_bake() == {'FINISHED'}
common.write_result(args.out, messages=messages)
for case, text in messages.items():
    print(f"{case:24s} {text}")
print("BAD_INPUT_OK")
