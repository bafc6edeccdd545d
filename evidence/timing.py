"""Time of each stage against vertex count, with Blender's per-frame shape-key evaluation measured in
the same run as the reference (part of python3 -m evidence).

Meshes: a small pose set as it is, and a larger one as it is and midpoint-refined (refinement.py), all
its poses refined with one shared topology. Stages (seconds):

  topology           MeshTopology from the polygons
  features           pose_features() of all keyframes
  manifold_build     ShapeManifold(): features, layout, Delaunay control mesh, Loop surface, domain
  weights_per_point  one domain point to keyframe weights (median over many points)
  frame_fast_1       one frame, fast reconstruction, one thread
  frame_fast_all     one frame, fast reconstruction, all threads (frames in parallel)
  blender_*          Blender evaluating one frame of its shape keys (median over a sequence)
"""

import pathlib
import sys
import time

import numpy as np

import shape_manifold as sm

from . import blender_baselines
from .cases import dataset_case
from .refinement import refine_midpoints


def _seconds(function):
    started = time.perf_counter()
    result = function()
    return time.perf_counter() - started, result


def stage_times(keyframes, corner_vertices, polygon_sizes, frames=4, weight_queries=200):
    """{stage: seconds} for one mesh: keyframes (n, #V, 3) and its polygons (see the module docstring)."""
    times = {}
    times["topology"], topology = _seconds(lambda: sm.MeshTopology.from_polygons(keyframes.shape[1], corner_vertices,
                                                                                  polygon_sizes))
    times["features"], _ = _seconds(lambda: sm.pose_features(topology, keyframes))
    options = sm.ShapeManifoldOptions(reconstruction=sm.ReconstructionOptions(mode=sm.ReconstructionMode.Fast))
    times["manifold_build"], manifold = _seconds(lambda: sm.ShapeManifold(topology, keyframes, options))
    spline = sm.InterpolatingSpline(manifold.keyframe_points)
    queries = spline.sample(weight_queries)
    per_point = [_seconds(lambda p=p: manifold.weights_at(p))[0] for p in queries]
    times["weights_per_point"] = float(np.median(per_point))
    points = spline.sample(frames + 2)[1:-1]            # between keyframes: real blends, not copies
    times["frame_fast_1"] = _seconds(lambda: manifold.sample(points, 1))[0] / frames
    times["frame_fast_all"] = _seconds(lambda: manifold.sample(points, 0))[0] / frames
    evaluated = blender_baselines.evaluate_in_blender(keyframes, corner_vertices, polygon_sizes, np.arange(len(keyframes)),
                                                      frames_per_segment=2, keep_frames=False)
    for method in blender_baselines.METHODS:
        times[method] = float(np.median(evaluated[method]["seconds"]))
    return times


def scaling_meshes(datasets_root, small="lion-poses", large="horse-poses", refinements=2):
    """[(label, keyframes, corner_vertices, polygon_sizes)]: the small set, then the large one refined
    0 .. refinements times ([] when the datasets are absent)."""
    root = pathlib.Path(datasets_root)
    meshes = []
    if (root / small).is_dir():
        case = dataset_case(root / small, 1)
        meshes.append((small, case.keyframes, case.corner_vertices, case.polygon_sizes))
    if (root / large).is_dir():
        case = dataset_case(root / large, 1)
        if np.any(case.polygon_sizes != 3):
            raise ValueError(f"{large} is not a triangle mesh: midpoint refinement needs triangles")
        poses, triangles = case.keyframes, case.corner_vertices.reshape(-1, 3)
        for level in range(refinements + 1):
            if level:
                poses, triangles = refine_midpoints(poses, triangles)
            label = large if level == 0 else f"{large} refined x{level}"
            meshes.append((label, poses, triangles.ravel(), np.full(len(triangles), 3, dtype=np.int32)))
    return meshes


def scaling(datasets_root, refinements=2):
    """[{"mesh", "vertices", "keyframes", stage: seconds ...}] for every scaling_meshes() entry, printing each."""
    rows = []
    for label, keyframes, corners, sizes in scaling_meshes(datasets_root, refinements=refinements):
        row = {"mesh": label, "vertices": int(keyframes.shape[1]), "keyframes": int(len(keyframes))}
        row.update(stage_times(keyframes, corners, sizes))
        print("timing " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in row.items()),
              file=sys.stderr, flush=True)
        rows.append(row)
    return rows
