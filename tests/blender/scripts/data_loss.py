"""Nothing of the artist's is lost: a failed PC2 write keeps the earlier bake, keys the user named like
the add-on's own survive every bake, a mesh shared by two objects and an object linked from a library are
refused, and API calls check every argument before changing anything and keep one-off bake options one-off.

    blender -b --factory-startup --python-exit-code 1 --python data_loss.py -- --out R.json --dir DIR
"""

import math
import pathlib
import sys

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--dir", {"required": True}))
obj = common.new_example("column")
from shape_manifold_addon import api, baking, pc2  # noqa: E402

folder = pathlib.Path(args.dir)
folder.mkdir(parents=True, exist_ok=True)
cases = {}


def expect_refusal(case, call, needle, target=None):
    """call() raises ShapeManifoldError mentioning `needle` and leaves `target` (default obj) unchanged."""
    target = target or obj
    before = common.snapshot(target)
    try:
        call()
    except api.ShapeManifoldError as error:
        assert needle.lower() in str(error).lower(), f"{case}: {error}"
        cases[case] = str(error)
    else:
        raise AssertionError(f"{case}: no error")
    assert common.snapshot(target) == before, f"{case}: the object changed"


# Keys the user named as the add-on names its own: they are keyframes like any other, and survive.
for name, amount in (("SM_bake_mine", 0.4), ("Shape Manifold Preview", -0.3)):
    block = obj.shape_key_add(name=name, from_mix=False)
    basis = common.key_coordinates(obj, "Basis")
    block.data.foreach_set("co", (basis + amount * np.c_[basis[:, 2], 0 * basis[:, 2], 0 * basis[:, 2]]).ravel())
user_before = common.user_keys(obj)
points = api.build(obj)
assert "SM_bake_mine" in points and "Shape Manifold Preview" in points, sorted(points)
api.path_through_keyframes(obj, closed=True)
api.preview(obj, 0.3)
api.bake(obj, frame_count=4, reconstruction='FAST')
assert len(api.baked_key_names(obj)) == 4 and "SM_bake_mine" not in api.baked_key_names(obj)
api.bake(obj, frame_count=5, reconstruction='FAST')
assert api.clear_bake(obj) == 5
user_after = [(n, v, c) for n, v, c in common.user_keys(obj)]
assert [(n, v) for n, v, _ in user_after] == [(n, v) for n, v, _ in user_before], (user_after, user_before)
assert all(np.array_equal(a[2], b[2]) for a, b in zip(user_after, user_before))
cases["user keys named like the add-on's"] = "kept"

# One-off bake options stay one-off; a bad value is refused before anything changes.
settings = obj.shape_manifold
quality, spacing = settings.reconstruction, settings.spacing
api.bake(obj, frame_count=4, reconstruction='FAST', spacing='SHAPE_CHANGE')
assert (settings.reconstruction, settings.spacing, settings.frame_count) == (quality, spacing, 48)
expect_refusal("bad enum value", lambda: api.bake(obj, frame_count=7, spacing='SIDEWAYS'), "spacing must be one of")
expect_refusal("bad number", lambda: api.bake(obj, frame_count=math.nan), "frame_count must be a number")
expect_refusal("bad flag", lambda: api.bake(obj, frame_count=7, ease_ends="yes"), "ease_ends must be True or False")
api.bake(obj, frame_count=np.int64(4), ease_ends=np.bool_(True), reconstruction='FAST')   # numpy's values are taken
assert len(api.baked_key_names(obj)) == 4 and settings.ease_ends is False
expect_refusal("nan path position", lambda: api.preview(obj, math.nan), "position must be a number")

# A PC2 write that fails leaves the shape-key bake in place.
bpy.ops.wm.save_as_mainfile(filepath=str(folder / "column.blend"))
obj = bpy.data.objects["Column"]
api.bake(obj, frame_count=4, reconstruction='FAST')
real_write = pc2.write


def failing_write(path, *arguments, **keywords):
    real_write(path, *arguments, **keywords)   # the file is written, then the disk "fills up"
    raise OSError(28, "No space left on device")


pc2.write = failing_write
expect_refusal("pc2 write fails", lambda: api.bake(obj, output='PC2', cache_filepath="//column.pc2",
                                                   reconstruction='FAST'), "could not write the pc2 file")
pc2.write = real_write
assert len(api.baked_key_names(obj)) == 4 and not list(folder.glob("column.pc2*")), list(folder.iterdir())
(folder / "a folder.pc2").mkdir()
expect_refusal("pc2 path is a folder", lambda: api.bake(obj, output='PC2', cache_filepath="//a folder.pc2"),
               "not a file")

# Two objects sharing one mesh: a bake would change both, so it is refused.
twin = obj.copy()
bpy.context.scene.collection.objects.link(twin)
expect_refusal("shared mesh", lambda: api.bake(twin, frame_count=4, reconstruction='FAST'), "shares its mesh",
               target=obj)
assert len(api.baked_key_names(obj)) == 4

# An object linked from a library: shape keys written on it are not saved, so a bake or a preview is refused.
bpy.ops.wm.save_as_mainfile(filepath=str(folder / "library.blend"), copy=True)
with bpy.data.libraries.load(str(folder / "library.blend"), link=True) as (_source, linked_data):
    linked_data.objects = ["Column"]
linked = linked_data.objects[0]
bpy.context.scene.collection.objects.link(linked)
assert linked.library is not None and linked.data.library is not None
expect_refusal("linked object", lambda: api.bake(linked, frame_count=4, reconstruction='FAST'), "linked from the library",
               target=linked)
expect_refusal("linked object preview", lambda: api.preview(linked, 0.3), "linked from the library", target=linked)
assert len(api.baked_key_names(linked)) == 4
expect_refusal("linked object clear", lambda: api.clear_bake(linked), "linked from the library", target=linked)
common.write_result(args.out, cases=cases)
print("DATA_LOSS_OK")
