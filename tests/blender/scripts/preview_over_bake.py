"""A preview shown over a bake does not spoil the bake: the timeline takes it away, a saved file does not
hold it (so that no exporter writes it; the open file keeps showing it), Clear Bake removes it with the
bake (and the action the bake created), and a mesh shared by two objects gets no preview.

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
# A preview shows alone over the bake (at frame 3 the bake's key 3 is at 1): Shape Key Lock on it, its
# value 0, so it adds to nothing; the artist's lock and active key come back when the timeline moves.
bpy.context.scene.frame_set(3)
blocks = obj.data.shape_keys.key_blocks
obj.active_shape_key_index = blocks.find("Bend Left")
api.preview(obj, 0.3)
preview = baking.preview_block(obj)
assert preview is not None
result = {"preview_moves": float(np.abs(common.key_coordinates(obj, preview.name) - frames[2]).max()),
          "preview_value": preview.value,
          "preview_shown_alone": float(np.abs(common.evaluated_now(obj) - common.key_coordinates(obj, preview.name)).max())}

shown, preview_name = common.key_coordinates(obj, preview.name), preview.name
# A save that fails (no save_post follows) leaves nothing released once the next save is done.
try:
    bpy.ops.wm.save_as_mainfile(filepath=str(folder / "no such folder" / "failed.blend"))
except RuntimeError:
    result["failed_save"] = True
# Saving writes the file without the preview key, and leaves the preview pinned in the open file.
bpy.ops.wm.save_as_mainfile(filepath=str(folder / "saved.blend"))
preview = baking.preview_block(obj)
result["pinned_after_saving"] = (preview is not None and obj.show_only_shape_key
                                 and blocks[obj.active_shape_key_index] == preview)
result["shown_after_saving"] = float(np.abs(common.evaluated_now(obj) - shown).max())
# The timeline plays the bake as baked, the artist's active key and lock are back, and the preview key goes
# once Blender is back in its loop: not under an exporter that steps the timeline while it holds the keys.
result["playback_error"] = max(float(np.abs(common.evaluated(obj, frame) - frames[frame - 1]).max()) for frame in (3, 5))
result["released"] = not obj.show_only_shape_key and blocks[obj.active_shape_key_index].name == "Bend Left"
bpy.ops.export_scene.fbx(filepath=str(folder / "animated.fbx"), use_selection=False, bake_anim=True)
result["preview_during_export"] = baking.preview_block(obj) is not None
import shape_manifold_addon  # noqa: E402
result["removal_pending"] = bpy.app.timers.is_registered(shape_manifold_addon._remove_released_previews)
shape_manifold_addon._remove_released_previews()   # what the event loop runs; a script run with -b runs no timers
result["preview_after_timeline"] = baking.preview_block(obj) is not None
# So an export then writes no preview: FBX writes every shape key, muted or not.
bpy.ops.export_scene.fbx(filepath=str(folder / "played.fbx"), use_selection=False)
result["preview_in_fbx"] = (folder / "played.fbx").read_bytes().count(preview_name.encode())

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

# The saved file, opened: no preview key, nothing pinned, the bake as baked.
bpy.ops.wm.open_mainfile(filepath=str(folder / "saved.blend"))
saved = bpy.data.objects["Column"]
result["saved_keys"] = [block.name for block in saved.data.shape_keys.key_blocks if not block.name.startswith("SM_bake_")]
result["saved_pinned"] = saved.show_only_shape_key
result["saved_active"] = saved.data.shape_keys.key_blocks[saved.active_shape_key_index].name
result["saved_shows_frame_3"] = float(np.abs(common.evaluated_now(saved) - frames[2]).max())
result["saved_playback_error"] = float(np.abs(common.evaluated(saved, 4) - frames[3]).max())

# Without a bake, over keys of the artist's that are on: the preview shows alone, and a file saved then
# shows and plays the artist's keys as they are (the preview adds nothing).
api.clear_bake(saved)
artists = saved.data.shape_keys.key_blocks["Bend Left"]
artists.value = 0.7
own = common.evaluated_now(saved)
api.preview(saved, 0.5)
result["over_keys_shown_alone"] = float(np.abs(common.evaluated_now(saved) - common.key_coordinates(saved, saved.shape_manifold.preview_key)).max())
bpy.ops.wm.save_as_mainfile(filepath=str(folder / "unbaked.blend"))
bpy.ops.wm.open_mainfile(filepath=str(folder / "unbaked.blend"))
reopened = bpy.data.objects["Column"]
result["unbaked_file_shows_own_keys"] = float(np.abs(common.evaluated_now(reopened) - own).max())
# A preview key at value 1, as files of earlier versions held it, adds nothing once the timeline moves.
api.preview(reopened, 0.5)
reopened.data.shape_keys.key_blocks[reopened.shape_manifold.preview_key].value = 1.0
result["legacy_value_played"] = float(np.abs(common.evaluated(reopened, 2) - own).max())

# Edit Mode after a preview edits the artist's active key, not the preview key.
import bmesh  # noqa: E402
blocks = reopened.data.shape_keys.key_blocks
reopened.active_shape_key_index = blocks.find("Bend Left")
api.preview(reopened, 0.4)
preview_name = reopened.shape_manifold.preview_key
preview_before = common.key_coordinates(reopened, preview_name)
bend_before = common.key_coordinates(reopened, "Bend Left")
bpy.context.view_layer.objects.active = reopened
bpy.ops.object.mode_set(mode='EDIT')
bpy.context.view_layer.update()
result["editing_active_key"] = blocks[reopened.active_shape_key_index].name
mesh = bmesh.from_edit_mesh(reopened.data)
for vertex in mesh.verts:
    vertex.co.z += 0.5
bmesh.update_edit_mesh(reopened.data)
bpy.ops.object.mode_set(mode='OBJECT')
result["preview_kept"] = float(np.abs(common.key_coordinates(reopened, preview_name) - preview_before).max())
result["edit_went_to_bend_left"] = float(np.abs(common.key_coordinates(reopened, "Bend Left") - bend_before - [0, 0, 0.5]).max())
common.write_result(args.out, **result)
