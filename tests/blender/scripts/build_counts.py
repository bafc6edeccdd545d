"""How often the add-on reads the keyframes and constructs a manifold over build, preview, bake and a
Quality change (a second bake in accurate mode, then one back in fast mode): counted by wrapping
blender_mesh.keyframe_stack and core._construct. A Quality change must not rebuild, and the bake in
each mode must give that mode's frames (the accurate bake against a manifold built accurate anew);
but while a background bake solves on the manifold, a Quality change builds a new one.

    blender -b --factory-startup --python build_counts.py -- --out R.json
"""

import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments()
common.new_example("column")
from shape_manifold_addon import api, blender_mesh, core  # noqa: E402

counts = {"reads": 0, "constructions": 0}


def counted(name, function):
    def wrapper(*arguments, **keywords):
        counts[name] += 1
        return function(*arguments, **keywords)
    return wrapper


core.blender_mesh.keyframe_stack = counted("reads", blender_mesh.keyframe_stack)
core._construct = counted("constructions", core._construct)

import bpy  # noqa: E402
obj = bpy.data.objects["Column"]
obj.shape_manifold.frame_count = 6
steps = {}
api.build(obj)
steps["build"] = dict(counts)
api.path_through_keyframes(obj, ["Basis", "Bend Left", "Bend Right", "S Curve"])
api.preview(obj, 0.3)
steps["preview"] = dict(counts)
obj.shape_manifold.reconstruction = 'FAST'
api.bake(obj, start_frame=1)
steps["bake fast"] = dict(counts)
fast = common.baked_frames(obj)
obj.shape_manifold.reconstruction = 'ACCURATE'
api.bake(obj, start_frame=1)
steps["bake accurate"] = dict(counts)
accurate = common.baked_frames(obj)

# The accurate bake's frames, against a manifold built anew in accurate mode (a second, independent route).
entry = core.current_entry(obj)
plan = core.plan_bake(obj)
sm = core._native()
options = core._options(sm, obj.shape_manifold, entry.names, entry.vertex_count)
assert options.reconstruction.mode == sm.ReconstructionMode.Accurate
fresh = sm.ShapeManifold(entry.manifold.topology, blender_mesh.keyframe_stack(obj.data, entry.names), options,
                         entry.keyframe_points)
expected, _ = fresh.sample_weights(plan.weights)
difference = float(np.abs(np.asarray(expected) - accurate).max())
common.write_result(args.out, steps=steps, accurate_vs_fresh=difference,
                    accurate_vs_fast=float(np.abs(accurate - fast).max()))
assert steps["bake accurate"]["constructions"] == 1, steps
assert difference < 1e-5, difference
assert float(np.abs(accurate - fast).max()) > 1e-6, "the Quality change did not change the solver"

# While a background bake solves on the manifold, a Quality change builds a new one and leaves it alone.
import threading  # noqa: E402
from shape_manifold_addon import bake_job  # noqa: E402
release = threading.Event()
plan = core.plan_bake(obj)
job = bake_job.BakeJob(plan, lambda plan, first, last: release.wait(10) and core.solve_bake(plan, first, last))
obj.shape_manifold.reconstruction = 'FAST'
during = core.build(obj)
release.set()
job.cancel()
assert during is not plan.entry, "a Quality change mutated the manifold a bake was solving on"
assert plan.entry.reconstruction == 'ACCURATE' and during.reconstruction == 'FAST'
