"""Opens a baked .blend in a Blender without the add-on (as a render farm does) and evaluates the mesh
at frames through the depsgraph: it must show the baked frames.

    blender -b --factory-startup FILE.blend --python-exit-code 1 --python play_without_addon.py -- --out R.json --frames F.npy --start 5
"""

import argparse
import json
import sys

import addon_utils
import bpy
import numpy as np

parser = argparse.ArgumentParser()
parser.add_argument("--out", required=True)
parser.add_argument("--frames", required=True)
parser.add_argument("--start", type=int, required=True)
parser.add_argument("--object", default="Column")
args = parser.parse_args(sys.argv[sys.argv.index("--") + 1:])

loaded, enabled = addon_utils.check("shape_manifold_addon")
assert not loaded and not enabled, "the add-on is loaded: this test needs a Blender without it"
assert "shape_manifold_addon" not in sys.modules and not hasattr(bpy.types.Object, "shape_manifold")

saved = np.load(args.frames)
obj = bpy.data.objects[args.object]
errors = {}
for index in (1, len(saved) - 2):
    frame = args.start + index
    bpy.context.scene.frame_set(frame)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    positions = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", positions)
    evaluated.to_mesh_clear()
    errors[frame] = float(np.abs(positions.reshape(-1, 3) - saved[index]).max())
    assert errors[frame] < 1e-5, (frame, errors[frame])
# Between two frames the keys cross-fade: not the Basis.
assert np.abs(saved[1] - saved[-2]).max() > 1e-2, "the two frames checked are the same shape"
with open(args.out, "w") as stream:
    json.dump({"errors": errors}, stream)
print("PLAY_WITHOUT_ADDON_OK")
