"""The add-on's Through Keyframes bake, the Python API of the package and the command line make the same
frames from the same keys in the same order: a closed path spaced by shape change (evened out through its keys, by default, and not), an
open one with eased ends, and one timed by the keys' frames. Writes the twisted bar's shape keys as OBJ files for the
command line (run by the test outside Blender) and the baked frames as .npy.

    blender -b --factory-startup --python-exit-code 1 --python addon_matches_cli.py -- --out R.json --dir DIR
"""

import pathlib
import sys
import warnings

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--dir", {"required": True}))
obj = common.new_example("twisted_bar")
from shape_manifold_addon import api, blender_mesh, native  # noqa: E402

sm = native.module()   # the add-on's bundled package

ORDER = ["Twist 270", "Basis", "Bend 90", "Twist Bend"]
KEY_FRAMES = [5, 7, 8, 14]
folder = pathlib.Path(args.dir)
folder.mkdir(parents=True, exist_ok=True)
corners, sizes = blender_mesh.polygons(obj.data)
for block in obj.data.shape_keys.key_blocks:
    sm.write_obj(str(folder / f"{block.name}.obj"), common.key_coordinates(obj, block.name).astype(np.float64),
                 corners, sizes)


def baked_frames():
    """(frames, #V, 3) coordinates of the shape keys the last bake wrote, in frame order."""
    return np.stack([blender_mesh.key_positions(obj.data.shape_keys.key_blocks[name]) for name in api.baked_key_names(obj)])


api.build(obj)
api.path_through_keyframes(obj, ORDER, closed=True)
count, _ = api.bake(obj, frame_count=20, spacing='SHAPE_CHANGE', reconstruction='FAST')
closed = baked_frames()
np.save(folder / "addon_frames.npy", closed)
# The closed path by default keeps an even speed through its keys, as the command line's; Slow at Turns
# plays the sequence's own weights, as --no-even-speed.
api.bake(obj, frame_count=20, spacing='SHAPE_CHANGE', reconstruction='FAST', key_speed='SLOW')
np.save(folder / "addon_slow_frames.npy", baked_frames())
with warnings.catch_warnings(record=True) as caught:   # a closed path has no ends to ease: said, and unchanged
    warnings.simplefilter("always")
    api.bake(obj, frame_count=20, spacing='SHAPE_CHANGE', reconstruction='FAST', ease_ends=True)
    closed_eased_unchanged = bool(np.array_equal(baked_frames(), closed))
    # Frames per segment are in equal steps: a spacing given with them is said to have no effect.
    api.bake(obj, frame_mode='PER_SEGMENT', frames_per_segment=4, spacing='ARC_LENGTH', reconstruction='FAST')
    # A free path has no keys to move through: a Speed given for it is said to have no effect.
    api.set_path(obj, 0.5 * np.array(list(api.keyframe_points(obj).values())[:3]))
    api.bake(obj, frame_count=6, key_speed='EVEN', reconstruction='FAST')
api.path_through_keyframes(obj, ORDER, closed=False)
api.bake(obj, frame_count=20, ease_ends=True, reconstruction='FAST')
np.save(folder / "addon_eased_frames.npy", baked_frames())
# Keys at their own frames: a frame at every frame between, as --key-frames makes them.
api.set_key_frames(obj, KEY_FRAMES)
timed_count, timed_start = api.bake(obj, frame_mode='KEY_FRAMES', reconstruction='FAST')
np.save(folder / "addon_timed_frames.npy", baked_frames())
refused = {}
for case, frames in (("unordered", [1, 5, 3, 9]), ("fractional", [1, 2.5, 4, 9]), ("not a number", [1, float("nan"), 4, 9])):
    try:
        api.set_key_frames(obj, frames)
        refused[case] = None
    except api.ShapeManifoldError as error:
        refused[case] = str(error)
# A closed path back at its first key before its last key's frame (Closed Path ticked after the frames were set).
obj.shape_manifold.path_closed = True
obj.shape_manifold.return_frame = 10
try:
    api.bake(obj, frame_mode='KEY_FRAMES', reconstruction='FAST')
    refused["return before the last key"] = None
except api.ShapeManifoldError as error:
    refused["return before the last key"] = str(error)
obj.shape_manifold.path_closed = False
common.write_result(args.out, count=count, order=ORDER, keys=[b.name for b in obj.data.shape_keys.key_blocks][:4],
                    closed_eased_unchanged=closed_eased_unchanged, warned=[str(w.message) for w in caught],
                    key_frames=KEY_FRAMES, timed=[timed_count, timed_start], refused=refused,
                    kept_frames=[item.frame for item in obj.shape_manifold.path_keys])
