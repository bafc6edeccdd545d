"""A chosen shape key that is a copy of another (a duplicated Basis to end a path at rest, a key not
sculpted yet) is the same keyframe: the manifold builds on the distinct shapes, the copy sits at its
original's point, and a path through the keys in list order visits it there. Baked through a Basis copy
at the end of the list, the frames are those of the path through the keyframes with the Basis named again
at the end, on an object without the copy.

    blender -b --factory-startup --python-exit-code 1 --python key_copies.py -- --out R.json
"""

import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments()
FRAMES = 13


def baked(obj, names=None):
    from shape_manifold_addon import api
    api.build(obj)
    api.path_through_keyframes(obj, names)
    api.bake(obj, frame_count=FRAMES, start_frame=1)
    return common.baked_frames(obj)


# Reference: the column's keys, the path named with the Basis again at its end.
plain = common.new_example("column")
from shape_manifold_addon import api, core  # noqa: E402
keys = [block.name for block in plain.data.shape_keys.key_blocks]
expected = baked(plain, keys + ["Basis"])

# The same keys with a copy of the Basis after them, every key ticked: Through Keyframes in list order.
obj = common.new_example("column")
obj.shape_key_add(name="Rest", from_mix=False)
before = common.user_keys(obj)
points = api.build(obj)
summary = core.built_summary(core.build(obj))
assert points["Rest"] == points["Basis"], points
assert len(core.build(obj).names) == len(keys), core.build(obj).names
list_order = [block.name for block in obj.data.shape_keys.key_blocks]
frames = baked(obj)
after = common.user_keys(obj)
unchanged = all(a[0] == b[0] and a[1] == b[1] and np.array_equal(a[2], b[2]) for a, b in zip(before, after))
basis = common.key_coordinates(obj, "Basis")
visits = [item.name for item in obj.shape_manifold.path_keys]

# A closed path may not end on a copy of its first key: it returns there by itself.
try:
    api.path_through_keyframes(obj, closed=True)
except api.ShapeManifoldError as error:
    closed_message = str(error)
else:
    raise AssertionError("a closed path ending on a copy of its first key was accepted")

labels = core.build(obj).labels()

# A copy sits at its original's point: placing it by hand is refused. A key placed by hand keeps its place
# while it is a copy, for when it is a shape of its own again.
try:
    core.move_keyframe_point(obj, "Rest", (0.5, 0.5))
except core.UserError as error:
    move_message = str(error)
else:
    raise AssertionError("a copy was placed by hand")
blocks = obj.data.shape_keys.key_blocks
halfway = 0.5 * (common.key_coordinates(obj, "Basis") + common.key_coordinates(obj, "Bend Left"))
blocks["Rest"].data.foreach_set("co", halfway.ravel())
obj.data.update()
placed = tuple(0.5 * np.add(points["Bend Right"], points["S Curve"]))
core.move_keyframe_point(obj, "Rest", placed)
blocks["Rest"].data.foreach_set("co", basis.ravel())
obj.data.update()
core.build(obj)
item = obj.shape_manifold.keyframes["Rest"]
kept_while_a_copy = item.override and np.allclose(tuple(item.point), placed)
blocks["Rest"].data.foreach_set("co", halfway.ravel())
obj.data.update()
placed_again = np.allclose(api.keyframe_points(obj)["Rest"], placed)
common.write_result(
    args.out, move_message=move_message, kept_while_a_copy=bool(kept_while_a_copy), placed_again=bool(placed_again),
    summary=summary, visits=visits, list_order=list_order, labels=labels, closed_message=closed_message,
    unchanged=unchanged, frame_count=len(frames),
    largest_difference=float(np.abs(frames - expected).max()) if frames.shape == expected.shape else None,
    first_from_basis=float(np.abs(frames[0] - basis).max()), last_from_basis=float(np.abs(frames[-1] - basis).max()))
