"""The PC2 option: a point cache next to the saved .blend and a Mesh Cache modifier that plays it
from the start frame; switching back to shape keys removes the modifier.

    blender -b --factory-startup --python-exit-code 1 --python pc2_bake.py -- --out R.json --dir DIR
"""

import pathlib
import sys

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--dir", {"required": True}))
common.enable_addon()
from shape_manifold_addon import api, blender_mesh, pc2  # noqa: E402

obj = common.new_example("cloth")
folder = pathlib.Path(args.dir)
folder.mkdir(parents=True, exist_ok=True)
bpy.ops.wm.save_as_mainfile(filepath=str(folder / "cloth_pc2.blend"))
obj = bpy.data.objects["Cloth"]
api.path_through_keyframes(obj, ["Wave 0", "Wave 90", "Wave 180", "Wave 270"], closed=True)
count, start = api.bake(obj, output='PC2', cache_filepath="//cloth.pc2", start_frame=10, frame_mode='PER_SEGMENT',
                        frames_per_segment=6, reconstruction='FAST')
assert (count, start) == (24, 10), (count, start)   # closed path of 4 segments x 6
frames, header_start, sampling = pc2.read(folder / "cloth.pc2")
assert frames.shape == (24, len(obj.data.vertices), 3) and sampling == 1.0
modifier = obj.modifiers[blender_mesh.CACHE_MODIFIER]
assert modifier.type == 'MESH_CACHE' and modifier.cache_format == 'PC2' and modifier.filepath == "//cloth.pc2"
assert not api.baked_key_names(obj), "the PC2 bake wrote shape keys"
errors = []
for index in (0, 7, 23):
    errors.append(float(np.abs(common.evaluated(obj, start + index) - frames[index]).max()))
assert max(errors) < 1e-5, errors
# The keyframes lie on the path (frames 0, 6, 12, 18 sit on the path points).
wave90 = common.key_coordinates(obj, "Wave 90")
assert np.abs(frames[6] - wave90).max() < 1e-3 * np.ptp(wave90, axis=0).max(), np.abs(frames[6] - wave90).max()
bpy.ops.wm.save_mainfile()

# Back to shape keys: the modifier goes, the keys come.
count, _ = api.bake(obj, output='SHAPE_KEYS', frame_mode='COUNT', frame_count=12)
assert blender_mesh.CACHE_MODIFIER not in obj.modifiers and len(api.baked_key_names(obj)) == 12
common.write_result(args.out, errors=errors)
print("PC2_OK")
