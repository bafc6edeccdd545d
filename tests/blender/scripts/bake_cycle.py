"""Build, bake, re-bake, undo and save on the column example, through the operators as a script uses them.

    blender -b --factory-startup --python-exit-code 1 --python bake_cycle.py -- --out R.json --blend F.blend --frames F.npy

Checks: the bake writes one key per frame, keyed LINEAR 0/1/0 so that each shows alone at its frame (the
evaluated mesh equals the key there); the user's keys and values never change; a re-bake with another
frame count replaces only the add-on's keys; one undo restores everything as before a bake. Saves the
baked file (--blend) and its frames (--frames) for the reload and no-add-on tests.
"""

import pathlib
import sys

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--blend", {"required": True}), ("--frames", {"required": True}))
common.enable_addon()
from shape_manifold_addon import animation, api  # noqa: E402

obj = common.new_example("column")
# A user's own animation on a user key must survive every bake.
obj.data.shape_keys.key_blocks["Bend Forward"].value = 0.0
obj.data.shape_keys.key_blocks["Bend Forward"].keyframe_insert("value", frame=30)
user_before = common.user_keys(obj)

# Choose keyframes through the operator (all five: the Basis is one of them).
names = ["Basis", "Bend Left", "Bend Right", "Bend Forward", "S Curve"]
assert bpy.ops.object.shape_manifold_set_keyframes(keyframes=[{"name": n} for n in names]) == {'FINISHED'}
assert bpy.ops.object.shape_manifold_build() == {'FINISHED'}
settings = obj.shape_manifold
assert [k.name for k in settings.keyframes] == ["Basis", "Bend Left", "Bend Right", "Bend Forward", "S Curve"]
assert all(k.has_point for k in settings.keyframes)
points = api.keyframe_points(obj)
assert bpy.ops.object.shape_manifold_set_path(
    points=[{"name": name, "co": points[name]} for name in ("Basis", "Bend Left", "S Curve", "Bend Right")]) == {'FINISHED'}
settings.start_frame, settings.frame_count, settings.spacing = 5, 24, 'ARC_LENGTH'
# api.sample at the keyframes' own points gives the keyframes back (exact interpolation).
sampled = api.sample(obj, [points["Bend Left"], points["S Curve"]])
for frame, name in zip(sampled, ("Bend Left", "S Curve")):
    reference = common.key_coordinates(obj, name)
    assert np.abs(frame - reference).max() < 1e-3 * np.ptp(reference, axis=0).max(), name

# -- first bake -----------------------------------------------------------------------------------------
assert bpy.ops.object.shape_manifold_bake() == {'FINISHED'}
obj = bpy.data.objects["Column"]
names = [b.name for b in obj.data.shape_keys.key_blocks if b.name.startswith("SM_bake_")]
assert names == [f"SM_bake_{i:04d}" for i in range(1, 25)], names
assert obj.shape_manifold.baked_start == 5 and obj.shape_manifold.baked_count == 24
fcurves = animation.fcurves_of(obj.data.shape_keys)
for index, name in enumerate(names):
    fcurve = fcurves.find(animation.value_path(name))
    frame = 5 + index
    pulse = [(frame - 1, 0.0), (frame, 1.0), (frame + 1, 0.0)][index == 0:3 - (index == len(names) - 1)]
    assert [tuple(p.co) for p in fcurve.keyframe_points] == pulse, (name, [tuple(p.co) for p in fcurve.keyframe_points])
    assert all(p.interpolation == 'LINEAR' for p in fcurve.keyframe_points)
frames = common.baked_frames(obj)
for frame in (5, 12, 28):
    shown = common.evaluated(obj, frame)
    assert np.abs(shown - frames[frame - 5]).max() < 1e-5, (frame, np.abs(shown - frames[frame - 5]).max())
# Before and after the baked frames the first and the last hold, as an animation holds its ends.
for frame, held in ((1, frames[0]), (4, frames[0]), (29, frames[-1]), (250, frames[-1])):
    assert np.abs(common.evaluated(obj, frame) - held).max() < 1e-5, frame
# The first frame is the Basis (the path starts at its keyframe), so the sequence starts on the user's pose.
assert np.abs(frames[0] - common.key_coordinates(obj, "Basis")).max() < 1e-4
user_after = common.user_keys(obj)
assert [(n, v) for n, v, _ in user_after] == [(n, v) for n, v, _ in user_before]
assert all(np.array_equal(a[2], b[2]) for a, b in zip(user_after, user_before))
assert fcurves.find(animation.value_path("Bend Forward")) is not None   # the user's F-curve is still there

# -- re-bake with fewer frames: only the add-on's keys are replaced -----------------------------------------
obj.shape_manifold.frame_count = 10
assert bpy.ops.object.shape_manifold_bake() == {'FINISHED'}
obj = bpy.data.objects["Column"]
names = [b.name for b in obj.data.shape_keys.key_blocks if b.name.startswith("SM_bake_")]
assert names == [f"SM_bake_{i:04d}" for i in range(1, 11)], names
bake_paths = [f.data_path for f in animation.fcurves_of(obj.data.shape_keys) if "SM_bake_" in f.data_path]
assert len(bake_paths) == 10, bake_paths
user_after = common.user_keys(obj)
assert [(n, v) for n, v, _ in user_after] == [(n, v) for n, v, _ in user_before]
assert all(np.array_equal(a[2], b[2]) for a, b in zip(user_after, user_before))

# -- one undo restores the state before the bake ----------------------------------------------------------
# Operators called from a script push no undo step of their own; the window manager pushes one after an
# operator with the UNDO flag (one click of Bake). Do what it does, then undo once.
bpy.ops.ed.undo_push(message="before the third bake")
before_third = common.snapshot(bpy.data.objects["Column"])
obj = bpy.data.objects["Column"]
obj.shape_manifold.frame_count = 16
assert bpy.ops.object.shape_manifold_bake() == {'FINISHED'}
assert len(common.baked_frames(bpy.data.objects["Column"])) == 16
bpy.ops.ed.undo_push(message="Bake")
bpy.ops.ed.undo()
obj = bpy.data.objects["Column"]
after_undo = common.snapshot(obj)
if after_undo != before_third:
    for k in before_third:
        if before_third[k] != after_undo.get(k):
            print("DIFF", k, str(before_third[k])[:300], "||", str(after_undo.get(k))[:300])
assert after_undo == before_third, "one undo did not restore the state before the bake"
assert len(common.baked_frames(obj)) == 10

# -- bake again and save, for the reload and no-add-on tests ------------------------------------------------
assert bpy.ops.object.shape_manifold_bake() == {'FINISHED'}
obj = bpy.data.objects["Column"]
frames = common.baked_frames(obj)
np.save(args.frames, frames)
bpy.ops.wm.save_as_mainfile(filepath=args.blend)
common.write_result(args.out, frames=len(frames), vertices=frames.shape[1],
                    keys=[b.name for b in obj.data.shape_keys.key_blocks])
print("BAKE_CYCLE_OK")
