"""Opens a baked .blend (the file argument of blender) with the add-on, checks that the settings came
back, and re-bakes without building first (the manifold is rebuilt on demand): the frames must be
identical to the saved ones.

    blender -b --factory-startup FILE.blend --python-exit-code 1 --python reopen_rebake.py -- --out R.json --frames F.npy
"""

import pathlib
import sys

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--frames", {"required": True}))
common.enable_addon()
from shape_manifold_addon import core  # noqa: E402

saved = np.load(args.frames)
obj = bpy.data.objects["Column"]
settings = obj.shape_manifold
assert [k.name for k in settings.keyframes] == ["Basis", "Bend Left", "Bend Right", "Bend Forward", "S Curve"]
assert all(k.has_point for k in settings.keyframes)
assert len(settings.path_points) == 4 and settings.start_frame == 5 and settings.frame_count == 10
assert settings.spacing == 'ARC_LENGTH' and settings.baked_count == 10
assert core.current_entry(obj) is None, "a manifold was cached across the reload"
assert np.array_equal(common.baked_frames(obj), saved), "the saved file's bake keys differ from the saved frames"

bpy.context.view_layer.objects.active = obj
assert bpy.ops.object.shape_manifold_bake() == {'FINISHED'}
obj = bpy.data.objects["Column"]
again = common.baked_frames(obj)
difference = float(np.abs(again - saved).max())
assert again.shape == saved.shape
assert difference == 0.0, f"re-bake after reload differs by {difference}"
# The domain comes back too: the built manifold places the keyframes where the file says.
entry = core.current_entry(obj)
stored = np.array([tuple(k.point) for k in settings.keyframes])
assert np.abs(entry.keyframe_points - stored).max() < 1e-6
common.write_result(args.out, frames=len(again), max_difference=difference)
print("REOPEN_REBAKE_OK")
