"""A preview shown over a bake does not spoil the bake: the timeline hides it, a saved file holds it
hidden (and the open file keeps showing it), Clear Bake removes it with the bake (and the action the bake
created), and a mesh shared by two objects gets no preview.

    blender -b --factory-startup --python-exit-code 1 --python preview_over_bake.py -- --out R.json --dir DIR
"""

import pathlib
import sys

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--dir", {"required": True}))
obj = common.new_example("column")
from shape_manifold_addon import animation, api, baking  # noqa: E402

folder = pathlib.Path(args.dir)
folder.mkdir(parents=True, exist_ok=True)
api.build(obj)
api.path_through_keyframes(obj)
api.bake(obj, start_frame=1, frame_count=6, reconstruction='FAST')
frames = common.baked_frames(obj)
api.preview(obj, 0.3)
preview = baking.preview_block(obj)
assert preview is not None and preview.value == 1.0
result = {"preview_moves": float(np.abs(common.key_coordinates(obj, preview.name) - frames[2]).max())}

# A save that fails (no save_post follows) leaves nothing hidden once the next save is done.
try:
    bpy.ops.wm.save_as_mainfile(filepath=str(folder / "no such folder" / "failed.blend"))
except RuntimeError:
    result["failed_save"] = True
# Saving writes the preview hidden and unpinned (as the path editor pins it), and leaves it showing and
# pinned in the open file.
obj.active_shape_key_index = obj.data.shape_keys.key_blocks.find(preview.name)
obj.show_only_shape_key = True
bpy.ops.wm.save_as_mainfile(filepath=str(folder / "saved.blend"))
result["value_after_saving"] = baking.preview_block(obj).value
result["pinned_after_saving"] = obj.show_only_shape_key
obj.show_only_shape_key = False
# The timeline plays the bake as baked.
result["playback_error"] = max(float(np.abs(common.evaluated(obj, frame) - frames[frame - 1]).max()) for frame in (3, 5))
result["value_after_playing"] = baking.preview_block(obj).value

# Clear Bake takes the preview with it: the object is back at its rest shape.
api.preview(obj, 0.6)
action = obj.data.shape_keys.animation_data.action.name   # the bake's: the column's keys had no action
api.clear_bake(obj)
animation_data = obj.data.shape_keys.animation_data
result["action_after_clear"] = animation_data.action is not None if animation_data else False
result["action_left"] = action in bpy.data.actions
result["preview_after_clear"] = baking.preview_block(obj) is not None
result["rest_error"] = float(np.abs(common.evaluated(obj, 2) - common.key_coordinates(obj, "Basis")).max())

# An action of the user's stays, with its F-curves, through a bake and its clearing.
obj.data.shape_keys.key_blocks["Bend Left"].keyframe_insert("value", frame=3)
users_action = obj.data.shape_keys.animation_data.action
api.bake(obj, start_frame=1, frame_count=6, reconstruction='FAST')
api.clear_bake(obj)
result["users_action_kept"] = (obj.data.shape_keys.animation_data.action == users_action
                               and [f.data_path for f in animation.fcurves_of(obj.data.shape_keys)]
                               == ['key_blocks["Bend Left"].value'])

# Two objects sharing one mesh: a preview would change both, so it is refused.
twin = obj.copy()
bpy.context.scene.collection.objects.link(twin)
try:
    api.preview(twin, 0.3)
except api.ShapeManifoldError as error:
    result["shared_mesh"] = str(error)
result["keys_after_shared"] = [block.name for block in obj.data.shape_keys.key_blocks]

# The saved file, opened: its preview key is there, hidden.
bpy.ops.wm.open_mainfile(filepath=str(folder / "saved.blend"))
saved = bpy.data.objects["Column"]
result["saved_value"] = saved.data.shape_keys.key_blocks[saved.shape_manifold.preview_key].value
result["saved_pinned"] = saved.show_only_shape_key
result["saved_playback_error"] = float(np.abs(common.evaluated(saved, 4) - frames[3]).max())
common.write_result(args.out, **result)
