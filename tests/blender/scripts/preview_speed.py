"""Live-preview rate on a real pose set, printed as figures (a benchmark: nothing here asserts a time) (default: the 8.4k-vertex horse of ../shared/datasets): builds a
mesh with one shape key per pose, builds the manifold, then moves a point across the domain and times
each update as the path editor does it (fast solve, foreach_set into the preview key, mesh update,
depsgraph evaluation).

    blender -b --factory-startup --python-exit-code 1 --python preview_speed.py -- --out R.json --poses DIR [--updates 60]
"""

import pathlib
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--poses", {"required": True}), ("--updates", {"type": int, "default": 60}))
common.enable_addon()
from shape_manifold_addon import blender_mesh, core, native  # noqa: E402

sm = native.module()
files = sorted(pathlib.Path(args.poses).glob("*.obj"), key=lambda p: (len(p.stem), p.stem))
meshes = [sm.read_mesh(str(path)) for path in files]
positions, corners, sizes = meshes[0]
polygons = np.split(corners, np.cumsum(sizes)[:-1])
bpy.ops.wm.read_factory_settings(use_empty=True)
common.enable_addon()
mesh = bpy.data.meshes.new("Poses")
mesh.from_pydata(positions.tolist(), [], [p.tolist() for p in polygons])
obj = bpy.data.objects.new("Poses", mesh)
bpy.context.scene.collection.objects.link(obj)
bpy.context.view_layer.objects.active = obj
obj.shape_key_add(name="Basis")
for path, (pose, _, _) in zip(files[1:], meshes[1:]):
    obj.shape_key_add(name=path.stem).data.foreach_set("co", pose.astype(np.float32).ravel())
obj.data.shape_keys.key_blocks[0].data.foreach_set("co", positions.astype(np.float32).ravel())

started = time.perf_counter()
entry = core.build(obj)
build_seconds = time.perf_counter() - started
outline = entry.outline
centre = entry.keyframe_points.mean(axis=0)
solve_times = []
for step in range(args.updates):
    t = step / max(args.updates - 1, 1)
    point = centre + 0.8 * (outline[int(t * (len(outline) - 1))] - centre)
    started = time.perf_counter()
    entry.manifold.preview(point)
    solve_times.append(time.perf_counter() - started)
solve = float(np.median(solve_times[1:]))
times = []
for step in range(args.updates):
    t = step / max(args.updates - 1, 1)
    point = centre + 0.8 * (outline[int(t * (len(outline) - 1))] - centre)
    started = time.perf_counter()
    core.preview_at(obj, point, entry)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    depsgraph.update()
    obj.evaluated_get(depsgraph)
    times.append(time.perf_counter() - started)
times = np.array(times[1:])
rate = 1.0 / float(np.median(times))
# What the artist sees after the last update: the preview key holds the solver's shape at that point.
shown = np.empty(3 * len(mesh.vertices), dtype=np.float32)
obj.data.shape_keys.key_blocks[blender_mesh.PREVIEW_KEY].data.foreach_get("co", shown)
expected, _ = entry.manifold.preview(point)
preview_error = float(np.abs(shown.reshape(-1, 3) - expected).max() / sm.bounding_box_diagonal(expected))
common.write_result(args.out, vertices=len(mesh.vertices), keyframes=len(entry.names), build_seconds=build_seconds,
                    median_ms=1000 * float(np.median(times)), max_ms=1000 * float(times.max()), rate=rate,
                    solve_ms=1000 * solve, addon_ms=1000 * (float(np.median(times)) - solve),
                    updates=len(times) + 1, preview_error=preview_error)
print(f"PREVIEW_SPEED {len(mesh.vertices)} vertices, {len(entry.names)} keyframes: build {build_seconds:.2f} s, "
      f"update median {1000 * np.median(times):.1f} ms (max {1000 * times.max():.1f} ms, of which the fast solve "
      f"{1000 * solve:.1f} ms): {rate:.0f} per second")
