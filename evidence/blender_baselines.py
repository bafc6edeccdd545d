"""Blender's own shape-key interpolation of a keyframe sequence, evaluated by Blender itself.

The same file has two halves. Outside Blender, evaluate_in_blender() writes the keyframes to an .npz,
runs this file inside `blender -b` and reads Blender's frames back. Inside Blender (run as a script),
it builds one mesh object per method from the keyframes, animates it and reads every frame's evaluated
vertex positions through the depsgraph:

  blender_linear       relative shape keys whose values are keyed 0/1 with linear F-curves, so that frame
                       i * m shows keyframe path[i] and frames between blend two keys linearly
  blender_bezier       the same keys with the F-curves as keying leaves them (Bezier, auto-clamped
                       handles: what an artist gets by keying the sliders): two keys are blended
                       linearly, in a timing that eases out of every key and into the next
  blender_catmull_rom  absolute shape keys (use_relative off), one per path keyframe, eval_time keyed
                       linearly so that frame i * m sits on key i, interpolation KEY_CATMULL_ROM
  blender_bspline      the same with KEY_BSPLINE (an approximating spline: it does not pass the keys)

A closed path (a cycle) has P m frames and runs from its last key back to its first: the linear keys
blend path[-1] -> path[0] on the last step, and the absolute keys are path[-1], path[0] .. path[-1],
path[0], path[1], so that each spline segment, the seam's too, sees the cycle's neighbours of its keys.

    blender -b --factory-startup --python-exit-code 1 --python blender_baselines.py -- IN.npz OUT.npz

IN.npz holds keyframes (n, #V, 3), corner_vertices, polygon_sizes (Blender's polygon layout), path
(P,) keyframe indices in visiting order, frames_per_segment m, closed (1: a cycle) and keep_frames (0:
timing only). OUT.npz holds, per method, frames_<method> (frame_count(P, m, closed), #V, 3) float32
(Blender's precision) and seconds_<method>, the wall time of each frame's evaluation (frame_set plus
reading the positions).
"""

import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

METHODS = ("blender_linear", "blender_bezier", "blender_catmull_rom", "blender_bspline")
_ABSOLUTE_INTERPOLATION = {"blender_catmull_rom": "KEY_CATMULL_ROM", "blender_bspline": "KEY_BSPLINE"}


def frame_count(path_length, frames_per_segment, closed=False):
    """Frames of a sequence visiting path_length keyframes with frames_per_segment frames per step:
    (P - 1) m + 1, or P m for a closed one (its last frame is followed by its first)."""
    return path_length * frames_per_segment if closed else (path_length - 1) * frames_per_segment + 1


def shown_keys(path, closed):
    """(P,) or closed (P + 1,) keyframe indices shown at frames 0, m, 2 m, ...: a cycle ends where it began."""
    path = np.asarray(path)
    return np.append(path, path[0]) if closed else path


def blender_executable():
    """The Blender to run: $BLENDER, else blender on PATH; RuntimeError if there is none."""
    blender = os.environ.get("BLENDER") or shutil.which("blender")
    if blender is None:
        raise RuntimeError("Blender not found: put blender on PATH or set BLENDER")
    return blender


def evaluate_in_blender(keyframes, corner_vertices, polygon_sizes, path, frames_per_segment,
                        keep_frames=True, timeout=3600, closed=False):
    """Runs Blender on the keyframes and returns {method: {"frames": (F, #V, 3) float64 or None,
    "seconds": (F,) per-frame evaluation times}} for every name in METHODS, plus "blender_version".

    keyframes (n, #V, 3); corner_vertices, polygon_sizes: the polygons (as read_mesh returns them);
    path: keyframe indices in visiting order (at least 2, consecutive ones different, closed: the last
    different from the first too); F is frame_count(len(path), frames_per_segment, closed). Raises
    ValueError on bad input, RuntimeError if Blender is missing or fails.
    """
    keyframes = np.asarray(keyframes, dtype=np.float64)
    if keyframes.ndim != 3 or keyframes.shape[2] != 3:
        raise ValueError(f"keyframes must have shape (n, #V, 3), got {keyframes.shape}")
    path = np.asarray(path, dtype=np.int64)
    if path.ndim != 1 or len(path) < 2 or path.min() < 0 or path.max() >= len(keyframes):
        raise ValueError(f"path must list at least 2 keyframe indices in [0, {len(keyframes)}), got {path.tolist()}")
    shown = shown_keys(path, closed)
    if np.any(shown[1:] == shown[:-1]):
        raise ValueError("path visits the same keyframe twice in a row"
                         + (" (closed: its last then its first)" if closed else ""))
    if int(frames_per_segment) < 1:
        raise ValueError(f"frames_per_segment must be at least 1, got {frames_per_segment}")
    with tempfile.TemporaryDirectory(prefix="blender_baselines_") as folder:
        given, taken = pathlib.Path(folder) / "in.npz", pathlib.Path(folder) / "out.npz"
        np.savez(given, keyframes=keyframes, corner_vertices=np.asarray(corner_vertices, dtype=np.int32),
                 polygon_sizes=np.asarray(polygon_sizes, dtype=np.int32), path=path,
                 frames_per_segment=int(frames_per_segment), closed=int(bool(closed)),
                 keep_frames=int(bool(keep_frames)))
        command = [blender_executable(), "-b", "--factory-startup", "--python-exit-code", "1",
                   "--python", str(pathlib.Path(__file__).resolve()), "--", str(given), str(taken)]
        process = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
        if process.returncode != 0 or not taken.exists():
            raise RuntimeError(f"Blender failed ({process.returncode}):\n{process.stdout[-3000:]}\n{process.stderr[-3000:]}")
        with np.load(taken) as out:
            results = {method: {"frames": out[f"frames_{method}"].astype(np.float64) if keep_frames else None,
                                "seconds": out[f"seconds_{method}"]} for method in METHODS}
            results["blender_version"] = str(out["blender_version"])
    return results


# -- inside Blender -------------------------------------------------------------------------------------

def _new_object(name, base, corner_vertices, polygon_sizes):
    """A mesh object at the base positions with the given polygons, linked to the scene."""
    import bpy
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(base))
    mesh.vertices.foreach_set("co", base.astype(np.float32).ravel())
    mesh.loops.add(len(corner_vertices))
    mesh.loops.foreach_set("vertex_index", corner_vertices)
    mesh.polygons.add(len(polygon_sizes))
    mesh.polygons.foreach_set("loop_start", np.concatenate([[0], np.cumsum(polygon_sizes)[:-1]]).astype(np.int32))
    mesh.polygons.foreach_set("loop_total", polygon_sizes)
    mesh.update(calc_edges=True)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _add_key(obj, name, positions):
    block = obj.shape_key_add(name=name, from_mix=False)
    block.data.foreach_set("co", positions.astype(np.float32).ravel())
    return block


def _linear_fcurves(id_data):
    for fcurve in id_data.animation_data.action.fcurves:
        for point in fcurve.keyframe_points:
            point.interpolation = 'LINEAR'


def _relative_object(method, keyframes, corner_vertices, polygon_sizes, shown, m):
    """Relative keys over the Basis keyframes[shown[0]]; at frame i * m key shown[i] is 1, the others 0;
    linear F-curves for blender_linear, keying's own (Bezier) for blender_bezier."""
    obj = _new_object(method, keyframes[shown[0]], corner_vertices, polygon_sizes)
    obj.shape_key_add(name="Basis", from_mix=False)
    blocks = {index: _add_key(obj, f"key {index}", keyframes[index]) for index in dict.fromkeys(shown[1:].tolist())
              if index != shown[0]}
    for step, index_shown in enumerate(shown.tolist()):
        for index, block in blocks.items():
            block.value = 1.0 if index == index_shown else 0.0
            block.keyframe_insert("value", frame=step * m)
    if method == "blender_linear":
        _linear_fcurves(obj.data.shape_keys)
    return obj


def absolute_key_order(path, closed):
    """(keyframe indices of the absolute keys in Blender's order, the places in that order of the keys
    shown at frames 0, m, 2 m, ...): open the path itself; closed path[-1], the shown_keys() and
    path[1], so that the cycle's neighbours surround every shown key."""
    path = np.asarray(path)
    shown = shown_keys(path, closed)
    if not closed:
        return shown, range(len(shown))
    return np.concatenate([path[-1:], shown, path[1:2]]), range(1, len(shown) + 1)


def _absolute_object(method, keyframes, corner_vertices, polygon_sizes, path, m, closed):
    """Absolute keys in absolute_key_order(); eval_time reaches shown key i at frame i * m."""
    order, shown_places = absolute_key_order(path, closed)
    obj = _new_object(method, keyframes[order[0]], corner_vertices, polygon_sizes)
    obj.shape_key_add(name="Basis", from_mix=False)
    for place, index in enumerate(order[1:].tolist(), start=1):
        _add_key(obj, f"{place}: key {index}", keyframes[index])
    key = obj.data.shape_keys
    key.use_relative = False
    for block in key.key_blocks:
        block.interpolation = _ABSOLUTE_INTERPOLATION[method]
    for step, place in enumerate(shown_places):
        key.eval_time = key.key_blocks[place].frame      # where Blender placed this key on the eval_time axis
        key.keyframe_insert("eval_time", frame=step * m)
    _linear_fcurves(key)
    return obj


def _evaluate_frames(obj, count, keep_frames):
    """Blender's evaluated positions of obj at frames 0 .. count - 1 and the seconds each frame took."""
    import bpy
    scene = bpy.context.scene
    vertex_count = len(obj.data.vertices)
    frames = np.empty((count if keep_frames else 1, vertex_count * 3), dtype=np.float32)
    seconds = np.empty(count)
    for frame in range(count):
        started = time.perf_counter()
        scene.frame_set(frame)
        evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
        evaluated.data.vertices.foreach_get("co", frames[frame if keep_frames else 0])
        seconds[frame] = time.perf_counter() - started
    return frames.reshape(-1, vertex_count, 3), seconds


def _blender_main(given, taken):
    import bpy
    bpy.ops.wm.read_factory_settings(use_empty=True)
    with np.load(given) as data:
        keyframes, corners, sizes = data["keyframes"], data["corner_vertices"], data["polygon_sizes"]
        path, m, keep = data["path"], int(data["frames_per_segment"]), bool(data["keep_frames"])
        closed = bool(data["closed"])
    count = frame_count(len(path), m, closed)
    out = {"blender_version": bpy.app.version_string}
    for method in METHODS:
        if method in ("blender_linear", "blender_bezier"):
            obj = _relative_object(method, keyframes, corners, sizes, shown_keys(path, closed), m)
        else:
            obj = _absolute_object(method, keyframes, corners, sizes, path, m, closed)
        out[f"frames_{method}"], out[f"seconds_{method}"] = _evaluate_frames(obj, count, keep)
        mesh = obj.data
        bpy.data.objects.remove(obj)
        bpy.data.meshes.remove(mesh)
        print(f"{method}: {count} frames, {np.median(out[f'seconds_{method}']) * 1e3:.2f} ms a frame", flush=True)
    np.savez(taken, **out)


if __name__ == "__main__":
    _blender_main(*sys.argv[sys.argv.index("--") + 1:][:2])
