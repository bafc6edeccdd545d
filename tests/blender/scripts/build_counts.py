"""How often the add-on reads the keyframes and constructs a manifold over build, preview, bake and a
Quality change (a second bake in accurate mode, then one back in fast mode): counted by wrapping
blender_mesh.keyframe_stack and core._construct. One read and one construction over all of it; a
Quality change must not rebuild, and the bake in each mode must give that mode's frames (the accurate
bake against a manifold built accurate anew); but while a background bake solves on the manifold, a
Quality change builds a new one. An edit of a keyframe (through the data API, and by foreach_set
followed by mesh.update()) is read again and builds anew; a change of a key's value is read again but
builds nothing new.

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
options = core._options(sm, obj, entry.names)
assert options.reconstruction.mode == sm.ReconstructionMode.Accurate
fresh = sm.ShapeManifold(entry.manifold.topology, blender_mesh.keyframe_stack(obj, entry.names), options,
                         entry.keyframe_points)
expected, _ = plan.frames.solve(fresh)
difference = float(np.abs(np.asarray(expected) - accurate).max())
common.write_result(args.out, steps=steps, accurate_vs_fresh=difference,
                    accurate_vs_fast=float(np.abs(accurate - fast).max()))
assert steps["bake accurate"] == {"reads": 1, "constructions": 1}, steps
assert difference < 1e-5, difference
assert float(np.abs(accurate - fast).max()) > 1e-6, "the Quality change did not change the solver"

# While a background bake solves on the manifold, a Quality change builds a new one and leaves it alone.
import threading  # noqa: E402
from shape_manifold_addon import bake_job  # noqa: E402
release = threading.Event()
plan = core.plan_bake(obj)
job = bake_job.BakeJob(plan, lambda plan, first, last, cancellation: release.wait(10) and core.solve_bake(plan, first, last))
obj.shape_manifold.reconstruction = 'FAST'
during = core.build(obj)
release.set()
job.stop()
assert during is not plan.entry, "a Quality change mutated the manifold a bake was solving on"
assert plan.entry.reconstruction == 'ACCURATE' and during.reconstruction == 'FAST'

# Cancelling a bake reaches the frames being solved: the solve is handed the job's Cancellation, and
# the Cancelled it then raises is the cancel's, not an error to report.
import time  # noqa: E402
handed = []


def solving_until_cancelled(plan, first, last, cancellation):
    handed.append(cancellation)
    while not cancellation.requested:
        time.sleep(0.01)
    raise core._native().Cancelled()


job = bake_job.BakeJob(plan, solving_until_cancelled)
deadline = time.monotonic() + 10
while not handed and time.monotonic() < deadline:
    time.sleep(0.01)
job.cancel()
while not job.finished and time.monotonic() < deadline:
    time.sleep(0.01)
assert handed and job.finished, "the cancel did not reach the frames being solved"
assert job.error is None and job.frames is None, job.error

# Edits are noticed: a keyframe's coordinate changed through the data API, then by foreach_set + update().
release_counts = dict(counts)
block = obj.data.shape_keys.key_blocks["Bend Left"]
moved = block.data[0].co.copy()
moved.z += 0.01
block.data[0].co = moved
edited = core.build(obj)
assert counts["reads"] == release_counts["reads"] + 1 and counts["constructions"] == release_counts["constructions"] + 1, counts
assert edited is not during
coordinates = np.empty(3 * len(block.data), dtype=np.float32)
block.data.foreach_get("co", coordinates)
coordinates[:3] += 0.01
block.data.foreach_set("co", coordinates)
obj.data.update()
again = core.build(obj)
assert counts["constructions"] == release_counts["constructions"] + 2 and again is not edited, counts
block.value = 0.4   # read again, found the same: the manifold stays
assert core.build(obj) is again and counts["constructions"] == release_counts["constructions"] + 2, counts
assert counts["reads"] == release_counts["reads"] + 3, counts

# A keyframe placed by hand: one construction, the others keep their computed points.
before = dict(counts)
computed = again.keyframe_points.copy()
moved_to = computed.mean(axis=0) + 0.05 * (computed[1] - computed.mean(axis=0))
placed = core.move_keyframe_point(obj, "Bend Left", moved_to)
index = placed.names.index("Bend Left")
assert counts["constructions"] == before["constructions"] + 1 and counts["reads"] == before["reads"], counts
assert np.allclose(placed.keyframe_points[index], moved_to)
others = [j for j in range(len(placed.names)) if j != index]
assert np.array_equal(placed.keyframe_points[others], computed[others])
