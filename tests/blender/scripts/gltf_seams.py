"""A mesh that came through glTF, as a game or web character's face rig does: Blender's importer (its
default, without Merge Vertices) stores a vertex once per UV and normal, so the mesh arrives cut open
along its UV seams and hard edges, the copies coinciding in every shape key. Its bake must keep the
copies together, and be the bake of the mesh before the round trip.

    blender -b --factory-startup --python-exit-code 1 --python gltf_seams.py -- --out R.json --glb FILE
"""

import pathlib
import sys

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--glb", {"required": True}))


def baked_frames(obj):
    """The keys in order, baked 8 frames a step: (frames, #V, 3) from the bake keys."""
    keys = [block.name for block in obj.data.shape_keys.key_blocks]
    api.build(obj)
    api.path_through_keyframes(obj, keys)
    api.bake(obj, start_frame=1, frame_mode="PER_SEGMENT", frames_per_segment=8)
    return np.stack([common.key_coordinates(obj, name).astype(np.float64) for name in api.baked_key_names(obj)])


original = common.new_example("twisted_bar")
from shape_manifold_addon import api  # noqa: E402
bpy.ops.object.mode_set(mode='EDIT')
bpy.ops.mesh.select_all(action='SELECT')
bpy.ops.uv.smart_project()   # UV islands, whose seams the export splits
bpy.ops.object.mode_set(mode='OBJECT')
rest = common.key_coordinates(original, "Basis").astype(np.float64)
expected = baked_frames(original)
api.clear_bake(original)   # the bake's keys stay out of the export
bpy.ops.export_scene.gltf(filepath=args.glb, export_format='GLB', export_morph=True, use_selection=True)

bpy.ops.wm.read_factory_settings(use_empty=True)
common.enable_addon()
np.bool = bool   # Debian's Blender 3.4 importer still uses np.bool, which NumPy 1.24 removed
bpy.ops.import_scene.gltf(filepath=args.glb)
imported = next(obj for obj in bpy.data.objects if obj.type == 'MESH')
arrived = common.key_coordinates(imported, "Basis").astype(np.float64)
# The original vertex of each imported one: the nearest in the rest pose (the round trip turns +z up into
# glTF's +y up and back).
source = np.argmin(np.linalg.norm(arrived[:, None, :] - rest[None, :, :], axis=2), axis=1)
frames = baked_frames(imported)
diagonal = np.linalg.norm(np.ptp(rest, axis=0))
gaps = [float(np.ptp(frames[:, source == v], axis=1).max()) for v in np.unique(source)]
common.write_result(args.out, vertices=len(rest), imported_vertices=len(arrived), frames=len(frames),
                    expected_frames=len(expected), largest_gap=max(gaps) / diagonal,
                    largest_distance=float(np.abs(frames - expected[:, source]).max()) / diagonal,
                    placement=float(np.abs(arrived - rest[source]).max()) / diagonal)
