"""A keyframe is the shape its shape key shows alone at value 1, as Blender blends relative keys: a key
relative to another key, or limited by a vertex group, is baked as the artist sees it, not as its stored
coordinates; muting a ticked key does not matter.

    blender -b --factory-startup --python-exit-code 1 --python key_semantics.py -- --out R.json
"""

import pathlib
import sys

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments()
obj = common.new_example("column")
from shape_manifold_addon import api  # noqa: E402

blocks = obj.data.shape_keys.key_blocks
basis = common.key_coordinates(obj, "Basis").astype(np.float64)
height = basis[:, 2]
# A key relative to another: stored as Bend Left plus a sideways push, so that it shows only the push.
pushed = obj.shape_key_add(name="Push", from_mix=False)
pushed.data.foreach_set("co", (common.key_coordinates(obj, "Bend Left") + [0.0, 0.3, 0.0]).ravel())
pushed.relative_key = blocks["Bend Left"]
# A key limited by a vertex group: the upper half of S Curve's change, fading in over the middle.
group = obj.vertex_groups.new(name="Upper")
share = np.clip((height - height.min()) / np.ptp(height) * 2.0 - 0.5, 0.0, 1.0)
for vertex, weight in enumerate(share):
    if weight > 0.0:
        group.add([vertex], float(weight), 'REPLACE')
blocks["S Curve"].vertex_group = "Upper"
blocks["Bend Forward"].mute = True
keys = ["Basis", "Push", "S Curve", "Bend Forward"]


def shown(name):
    """What Blender itself shows for key `name` alone at value 1 (the column has no modifiers)."""
    values = {block.name: (block.value, block.mute) for block in blocks}
    for block in blocks:
        block.value, block.mute = (1.0, False) if block.name == name else (0.0, block.mute)
    try:
        return common.evaluated(obj, bpy.context.scene.frame_current).astype(np.float64)
    finally:
        for block in blocks:
            block.value, block.mute = values[block.name]


expected = {name: shown(name) for name in keys}
stored = {name: common.key_coordinates(obj, name).astype(np.float64) for name in keys}
api.set_keyframes(obj, keys)
api.build(obj)
api.path_through_keyframes(obj, keys)
per_segment = 4
api.bake(obj, frame_mode='PER_SEGMENT', frames_per_segment=per_segment, spacing='PARAMETER', reconstruction='FAST')
frames = common.baked_frames(obj).astype(np.float64)
errors, stored_gaps = {}, {}
for j, name in enumerate(keys):
    frame = frames[j * per_segment]
    errors[name] = float(np.abs(frame - expected[name]).max())
    stored_gaps[name] = float(np.abs(stored[name] - expected[name]).max())

# Keys left at a value, or driven, add to the baked frames: the bake says so.
import warnings  # noqa: E402


def bake_warnings():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        api.bake(obj, frame_mode='PER_SEGMENT', frames_per_segment=2, reconstruction='FAST')
    return [str(warning.message) for warning in caught]


quiet = bake_warnings()
blocks["Bend Right"].value = 0.4
blocks["Push"].driver_add("value").driver.expression = "0.5"
quoted = obj.shape_key_add(name='Brow "Up"', from_mix=False)   # animated, at 0 on the current frame
for frame, value in ((1, 0.0), (10, 1.0)):
    quoted.value = value
    quoted.keyframe_insert("value", frame=frame)
stripped = obj.shape_key_add(name="Strip Key", from_mix=False)   # animated by an NLA strip only
strip_action = bpy.data.actions.new("Strip")
curve = strip_action.fcurves.new('key_blocks["Strip Key"].value')
curve.keyframe_points.insert(1, 0.0)
curve.keyframe_points.insert(10, 1.0)
obj.data.shape_keys.animation_data.nla_tracks.new().strips.new("Strip", 1, strip_action)
later = obj.shape_key_add(name="Later", from_mix=False)   # animated only after the bake's frames: adds nothing
for frame, value in ((100, 0.0), (110, 1.0)):
    later.value = value
    later.keyframe_insert("value", frame=frame)
bpy.context.scene.frame_set(1)
api.set_keyframes(obj, keys)   # keys added later are no keyframes of this bake
loud = bake_warnings()

# Fewer frames than the path visits keys: the bake says so.
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    api.bake(obj, frame_mode='COUNT', frame_count=3, spacing='PARAMETER', reconstruction='FAST')
few_frames = [str(warning.message) for warning in caught if "between frames" in str(warning.message)]

# Renaming or adding keys never changes which keys are keyframes by itself, and a path through a renamed
# key follows it as the keyframe list does, and bakes through it.
blocks["Bend Right"].name = "Bend Right Renamed"   # not a keyframe
blocks["Push"].name = "Pushed"                     # a keyframe
renamed_bake = api.bake(obj, frame_mode='COUNT', frame_count=7, spacing='PARAMETER', reconstruction='FAST')[0]
renamed_visits = [item.name for item in obj.shape_manifold.path_keys]
obj.shape_key_add(name="New Sculpt", from_mix=False)
after_renames = list(api.build(obj))
# A path through a key that is no longer a keyframe says so and changes nothing.
api.set_keyframes(obj, ["Basis", "Bend Forward", "S Curve"])
try:
    api.bake(obj, frame_mode='COUNT', frame_count=7, spacing='PARAMETER', reconstruction='FAST')
    unticked_path = None
except api.ShapeManifoldError as error:
    unticked_path = str(error)
common.write_result(args.out, errors=errors, stored_gaps=stored_gaps, frames=len(frames), quiet=quiet, loud=loud,
                    after_renames=after_renames, few_frames=few_frames, renamed_visits=renamed_visits,
                    renamed_bake=renamed_bake, unticked_path=unticked_path,
                    visits_after=[item.name for item in obj.shape_manifold.path_keys])
