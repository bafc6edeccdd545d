"""A path through keyframes follows renamed keys as the keyframe list does: a Keyframe Order layout is
built in the path's order under the new names, and a point placed by hand keeps its place. A key removed
while another is added is not taken for a rename: the bake says which key the path lost.

    blender -b --factory-startup --python-exit-code 1 --python path_renames.py -- --out R.json
"""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments()
obj = common.new_example("column")
from shape_manifold_addon import api, core  # noqa: E402

settings = obj.shape_manifold
blocks = obj.data.shape_keys.key_blocks
order = ["Basis", "Bend Forward", "Bend Left", "S Curve", "Bend Right"]   # not the key order
api.set_keyframes(obj, order)
api.build(obj, layout_method='SEQUENCE')
api.path_through_keyframes(obj, order)
settings.keyframes["Bend Left"].point = (0.3, 0.4)
settings.keyframes["Bend Left"].override = True
before = api.build(obj)

blocks["Bend Left"].name = "Lean Left"
blocks["S Curve"].name = "Snake"
renamed = api.build(obj)
visits = [item.name for item in settings.path_keys]
rebuilt_entry = core.build(obj, force=True)   # afresh, where build() above may have kept a manifold
rebuilt = {name: tuple(map(float, point)) for name, point in zip(rebuilt_entry.names, rebuilt_entry.keyframe_points)}
frames = api.bake(obj, frame_mode='COUNT', frame_count=9, spacing='PARAMETER', reconstruction='FAST')[0]

# A key removed and another added in one go look like a rename at the same place in the key order to the
# keyframe list, which passes the removed key's tick on; the path does not follow.
blocks["Bend Right"].value = 0.5
obj.shape_key_add(name="Unrelated Sculpt", from_mix=True)
blocks["Bend Right"].value = 0.0
obj.shape_key_remove(blocks["Snake"])
visits_before = [item.name for item in settings.path_keys]
try:
    api.bake(obj, frame_mode='COUNT', frame_count=9, spacing='PARAMETER', reconstruction='FAST')
    lost = None
except api.ShapeManifoldError as error:
    lost = str(error)
common.write_result(args.out, before=before, renamed=renamed, rebuilt=rebuilt, visits=visits, frames=frames,
                    lost=lost, path_kept=visits_before == [item.name for item in settings.path_keys])
