"""A bake whose keys the artist edited by hand (one deleted, with the F-curve Blender keeps of it) bakes
again cleanly at another start frame: every frame shows its own key alone, and no F-curve is left on a
key that is gone.

    blender -b --factory-startup --python-exit-code 1 --python rebake_after_edits.py -- --out R.json
"""

import pathlib
import sys

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments()
obj = common.new_example("column")
from shape_manifold_addon import animation, api  # noqa: E402

api.build(obj)
api.path_through_keyframes(obj)
api.bake(obj, frame_count=6, start_frame=1)
key = obj.data.shape_keys
deleted = api.baked_key_names(obj)[2]
obj.shape_key_remove(key.key_blocks[deleted])
left_by_blender = animation.value_path(deleted) in {f.data_path for f in animation.fcurves_of(key)}
api.bake(obj, frame_count=6, start_frame=11)
frames = common.baked_frames(obj)
shown = [float(np.abs(common.evaluated(obj, 11 + i) - frame).max()) for i, frame in enumerate(frames)]
paths = {f.data_path for f in animation.fcurves_of(key)}
orphans = sorted(path for path in paths if not any(path == animation.value_path(b.name) for b in key.key_blocks))
common.write_result(args.out, left_by_blender=left_by_blender, baked=len(frames), shown=shown, orphans=orphans,
                    points=[len(animation.fcurves_of(key).find(animation.value_path(name)).keyframe_points)
                            for name in api.baked_key_names(obj)])
