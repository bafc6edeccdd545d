"""A bake solved in the background is written only onto what it was solved for: an undo or an edit of the
keyframes, the path or the frame settings while it solves, or the object in Edit Mode when it is done,
leaves the object as it is, with a message; so does a script's bake while the panel bakes the object.

    blender -b --factory-startup --python-exit-code 1 --python stale_bake.py -- --out R.json
"""

import pathlib
import sys

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments()
obj = common.new_example("column")
from shape_manifold_addon import api, core  # noqa: E402

api.build(obj)
api.path_through_keyframes(obj)
obj.shape_manifold.frame_count = 6
cases = {}


def written_after(change):
    """Plans and solves a bake, applies change() (what the artist does while it solves), writes it: the
    error message, or None if it was written."""
    plan = core.plan_bake(obj)
    frames = core.solve_bake(plan, 0, len(plan.frames))
    undo = change()
    before = common.snapshot(obj)
    try:
        core.write_bake(obj, plan, frames, scene=bpy.context.scene)
        message = None
    except core.UserError as error:
        message = str(error)
        assert common.snapshot(obj) == before, "a refused bake changed the object"
    if undo is not None:
        undo()
    return message


def set_frame_count(count):
    obj.shape_manifold.frame_count = count
    return lambda: setattr(obj.shape_manifold, "frame_count", 6)


def enter_edit_mode():
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode='EDIT')
    return lambda: bpy.ops.object.mode_set(mode='OBJECT')


def move_a_key():
    block = obj.data.shape_keys.key_blocks["Bend Left"]
    block.data[0].co.z += 0.25
    obj.data.update()
    core.session.everything_changed()   # what an undo reports
    return None


def drop_the_last_key_of_the_path():
    obj.shape_manifold.path_keys.remove(len(obj.shape_manifold.path_keys) - 1)
    return None


# A script's bake while the panel bakes the same object is refused: the two would write over each other.
core.session.bakes_in_progress.add(obj.name)
try:
    api.bake(obj)
    cases["script during panel bake"] = None
except api.ShapeManifoldError as error:
    cases["script during panel bake"] = str(error)
finally:
    core.session.bakes_in_progress.discard(obj.name)
cases["unchanged"] = written_after(lambda: None)
cases["frame count"] = written_after(lambda: set_frame_count(9))
cases["edit mode"] = written_after(enter_edit_mode)
cases["keyframe moved"] = written_after(move_a_key)
cases["path shortened"] = written_after(drop_the_last_key_of_the_path)
common.write_result(args.out, cases=cases, baked_count=obj.shape_manifold.baked_count)
