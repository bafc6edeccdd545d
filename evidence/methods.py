"""The interpolation methods the evidence run compares, all on one Case (cases.py):

  blender_linear, blender_bezier,       Blender's own shape keys (blender_baselines.py)
  blender_catmull_rom, blender_bspline
  piecewise_linear      lengths and angles blended linearly between consecutive keyframes, reconstructed
                        with our Reconstructor on the linear vertex blend (C0 at the keyframes)
  ours_sequence         the shape manifold's frames of the keys in order (KeyframeSequence): C2 weights
                        of each step's two keys and their neighbours in the path only (the default for
                        keys in order)
  ours_exact            the shape manifold, exact interpolation, a cubic B-spline path through the keyframes'
                        domain points
  ours_progressive5     the same with the paper's five steps of progressive interpolation

Closed cases loop: the last step runs from the last path key back to the first. Each returns {"frames":
(F, #V, 3), "seconds_per_frame": float, "build_seconds": float} (ours_exact and ours_progressive5 also
"domain": domain_diagnostics()); frame i m is the path's i-th keyframe for every method that interpolates.
"""

import time

import numpy as np

import shape_manifold as sm
from shape_manifold import sampling

from . import blender_baselines
from .measures import interpolate_between_keys

OURS = {"ours_exact": (sm.InterpolationMode.Exact, 0), "ours_progressive5": (sm.InterpolationMode.Progressive, 5)}
OURS_SEQUENCE = "ours_sequence"
METHODS = blender_baselines.METHODS + ("piecewise_linear", OURS_SEQUENCE) + tuple(OURS)


def reconstruction_options(accurate):
    """ReconstructionOptions in accurate (Levenberg-Marquardt) or fast mode."""
    return sm.ReconstructionOptions(mode=sm.ReconstructionMode.Accurate if accurate else sm.ReconstructionMode.Fast)


def topology_of(case):
    """The MeshTopology of a case's polygons."""
    return sm.MeshTopology.from_polygons(case.keyframes.shape[1], case.corner_vertices, case.polygon_sizes)


def shape_manifold_frames(case, topology, interpolation, steps, accurate=False, threads=0):
    """Ours: a ShapeManifold over every keyframe, an interpolating spline through the path's keyframe
    points (closed for a closed case), frames_per_segment samples per segment (so every path keyframe is
    exactly a sample)."""
    started = time.perf_counter()
    options = sm.ShapeManifoldOptions(surface=sm.LoopSurfaceOptions(interpolation=interpolation, progressive_steps=steps),
                                      reconstruction=reconstruction_options(accurate))
    manifold = sm.ShapeManifold(topology, case.keyframes, options)
    spline = sm.InterpolatingSpline(manifold.keyframe_points[case.path], case.closed)
    points = spline.sample_per_segment(case.frames_per_segment)
    built = time.perf_counter()
    frames, _ = manifold.sample(points, threads)
    return {"frames": frames, "seconds_per_frame": (time.perf_counter() - built) / len(points),
            "build_seconds": built - started, "domain": domain_diagnostics(manifold, points)}


def keyframe_sequence_frames(case, topology, accurate=False, threads=0, even_speed=None):
    """Ours for keys in order: a ShapeManifold over every keyframe sampled along the KeyframeSequence of the
    path (closed for a closed case, ShapeManifold.sample_sequence()) as the front ends play it
    (sampling.played_sequence(): evened out when even_speed, or by default when closed),
    frames_per_segment samples per segment."""
    started = time.perf_counter()
    manifold = sm.ShapeManifold(topology, case.keyframes,
                                sm.ShapeManifoldOptions(reconstruction=reconstruction_options(accurate)))
    sequence = sampling.played_sequence(manifold, sm.KeyframeSequence(len(case.keyframes), case.path.tolist(),
                                                                      case.closed), even_speed)
    parameters = sequence.parameters_per_segment(case.frames_per_segment)
    built = time.perf_counter()
    frames, _ = manifold.sample_sequence(sequence, parameters, threads)
    return {"frames": frames, "seconds_per_frame": (time.perf_counter() - built) / len(parameters),
            "build_seconds": built - started}


def domain_diagnostics(manifold, points):
    """Why a path through the domain may not be smooth: folded tessellation triangles (the domain map
    folds over itself), samples outside the domain (snapped to its outline) and the most negative weight."""
    weights = np.array([manifold.weights_at(point) for point in points])
    return {"folded_triangles": manifold.domain.folded_triangle_count,
            "tessellation_triangles": len(manifold.domain.tessellation_triangles),
            "samples_outside": sum(not manifold.domain.locate(point).inside for point in points),
            "samples": len(points), "min_weight": float(weights.min())}


def piecewise_linear_frames(case, topology, accurate=False, threads=0):
    """Features blended linearly between consecutive path keyframes (closed: the last back to the first too),
    reconstructed on the vertex blend."""
    started = time.perf_counter()
    period = case.frame_count if case.closed else None
    features = sm.pose_features(topology, case.keyframes)[case.path]
    blended = interpolate_between_keys(features, case.key_frames, period)
    references = interpolate_between_keys(case.path_keyframes, case.key_frames, period)
    reconstructor = sm.Reconstructor(topology, reconstruction_options(accurate))
    built = time.perf_counter()
    frames, _ = sm.reconstruct_sequence(reconstructor, blended, references, threads)
    return {"frames": frames, "seconds_per_frame": (time.perf_counter() - built) / len(frames),
            "build_seconds": built - started}


def blender_frames(case):
    """Blender's four key interpolations of the case ({method: result} for blender_baselines.METHODS)."""
    evaluated = blender_baselines.evaluate_in_blender(case.keyframes, case.corner_vertices, case.polygon_sizes,
                                                      case.path, case.frames_per_segment, closed=case.closed)
    return {method: {"frames": evaluated[method]["frames"], "seconds_per_frame": float(np.median(evaluated[method]["seconds"])),
                     "build_seconds": 0.0} for method in blender_baselines.METHODS}


def all_frames(case, accurate=False, threads=0, even_speed=None):
    """{method: result or {"error": message}} for every name in METHODS; a method that refuses the
    case (ValueError, RuntimeError) is recorded, not fatal, so one bad case does not stop a run."""
    topology = topology_of(case)
    results = {}
    try:
        results.update(blender_frames(case))
    except RuntimeError as error:
        results.update({method: {"error": str(error)} for method in blender_baselines.METHODS})
    runs = {"piecewise_linear": lambda: piecewise_linear_frames(case, topology, accurate, threads),
            OURS_SEQUENCE: lambda: keyframe_sequence_frames(case, topology, accurate, threads, even_speed)}
    for method, (interpolation, steps) in OURS.items():
        runs[method] = lambda i=interpolation, s=steps: shape_manifold_frames(case, topology, i, s, accurate, threads)
    for method, run in runs.items():
        try:
            results[method] = run()
        except (ValueError, RuntimeError) as error:
            results[method] = {"error": str(error)}
    return results
