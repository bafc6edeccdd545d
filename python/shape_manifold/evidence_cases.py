"""The keyframe sequences the evidence run compares methods on (python3 -m shape_manifold.evidence).

A Case is keyframes, their polygons, the order a sequence visits them (its path) and the frames per
step; a captured case also holds the true frames between its keyframes. Three kinds:

  dataset   every pose set in a folder of mesh files (../shared/datasets/<set>), visited in file-name order
  example   the shape keys of blend_examples/make_examples.py (column, twisted bar), visited in key order
  captured  an analytic motion sampled every frame; every k-th frame is a keyframe, the rest are the truth
"""

import dataclasses
import importlib.util
import math
import pathlib

import numpy as np

from shape_manifold import cli
from shape_manifold.blender_baselines import frame_count

EXAMPLES_SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "blend_examples" / "make_examples.py"


@dataclasses.dataclass(frozen=True)
class Case:
    """kind: "dataset", "example" or "captured"; keyframes (n, #V, 3) with names (n,); corner_vertices,
    polygon_sizes: the shared polygons; path: keyframe indices in visiting order; frames_per_segment m:
    frame i m shows keyframe path[i]; truth: ((P - 1) m + 1, #V, 3) true frames or None; large_turn: a
    part turns by more than 180 degrees along the path (known from how the motion was made: keyframes
    alone cannot tell a 270 degree turn from a 90 degree one the other way)."""

    name: str
    kind: str
    description: str
    keyframes: np.ndarray
    keyframe_names: tuple
    corner_vertices: np.ndarray
    polygon_sizes: np.ndarray
    path: np.ndarray
    frames_per_segment: int
    truth: np.ndarray | None = None
    large_turn: bool = False

    @property
    def frame_count(self):
        """(P - 1) m + 1 frames: the path's P keyframes with m frames a step."""
        return frame_count(len(self.path), self.frames_per_segment)

    @property
    def key_frames(self):
        """(P,) frame index of each path keyframe."""
        return np.arange(len(self.path)) * self.frames_per_segment

    @property
    def path_keyframes(self):
        """(P, #V, 3) the keyframes in visiting order."""
        return self.keyframes[self.path]


def _polygon_arrays(polygons):
    return (np.array([v for polygon in polygons for v in polygon], dtype=np.int32),
            np.array([len(polygon) for polygon in polygons], dtype=np.int32))


def dataset_case(folder, frames_per_segment):
    """Case of every mesh file in folder (one shared connectivity), visited in file-name order.

    Raises ValueError as shape_manifold.cli.read_keyframes() for unreadable or mismatched files.
    """
    import shape_manifold as sm
    files = cli.keyframe_files([pathlib.Path(folder)])
    _, keyframes, corners, sizes = cli.read_keyframes(sm, files)
    names = tuple(path.stem for path in files)
    return Case(pathlib.Path(folder).name, "dataset", f"{len(files)} poses of {pathlib.Path(folder).name}, file-name order",
                keyframes, names, corners, sizes, np.arange(len(files)), frames_per_segment)


def dataset_cases(root, frames_per_segment):
    """A dataset_case() of every sub-folder of root holding mesh files, in name order ([] if root is absent)."""
    root = pathlib.Path(root)
    if not root.is_dir():
        return []
    folders = sorted(p for p in root.iterdir() if p.is_dir() and any(f.suffix.lower() in cli.MESH_SUFFIXES
                                                                     for f in p.iterdir()))
    return [dataset_case(folder, frames_per_segment) for folder in folders]


def load_make_examples():
    """The module blend_examples/make_examples.py of this checkout (numpy geometry), or None if absent."""
    if not EXAMPLES_SCRIPT.is_file():
        return None
    spec = importlib.util.spec_from_file_location("make_examples", EXAMPLES_SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def example_case(key, frames_per_segment, large_turn=False):
    """Case of blend_examples example `key` ("column", "twisted_bar"): Basis then its poses, in key order."""
    examples = load_make_examples()
    function, title = examples.EXAMPLES[key]
    positions, polygons, poses = function()
    corners, sizes = _polygon_arrays(polygons)
    names = ("Basis",) + tuple(poses)
    keyframes = np.stack([positions] + list(poses.values()))
    return Case(key, "example", f"{title} of blend_examples ({', '.join(names)})", keyframes, names, corners, sizes,
                np.arange(len(names)), frames_per_segment, large_turn=large_turn)


def captured_case(name, description, sequence, corners, sizes, step, large_turn=False):
    """Case whose keyframes are every step-th frame of the (F, #V, 3) sequence ((F - 1) % step == 0)."""
    sequence = np.asarray(sequence, dtype=np.float64)
    if (len(sequence) - 1) % step or len(sequence) < 2 * step + 1:
        raise ValueError(f"a captured sequence of {len(sequence)} frames does not split into steps of {step} "
                         "with at least 3 keyframes")
    keyframes = sequence[::step]
    names = tuple(f"frame {i * step}" for i in range(len(keyframes)))
    return Case(name, "captured", description, keyframes, names, corners, sizes, np.arange(len(keyframes)), step,
                sequence, large_turn)


def _turn_about_z(positions, angle):
    c, s = math.cos(angle), math.sin(angle)
    return positions @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def column_swing(step, keyframe_count=5, bend_degrees=100.0, swing_degrees=270.0):
    """Captured case: the blend_examples column bent by bend_degrees, its bend direction swinging round
    the vertical by swing_degrees at constant speed; keyframes every step-th frame."""
    examples = load_make_examples()
    positions, polygons, _ = examples.column()
    frames = frame_count(keyframe_count, step)
    sequence = []
    for direction in np.radians(swing_degrees) * np.arange(frames) / (frames - 1):
        bent = examples.bend(_turn_about_z(positions, -direction), math.radians(bend_degrees), "x")
        sequence.append(_turn_about_z(bent, direction))
    return captured_case("column_swing", f"column bent {bend_degrees:g} deg, bend direction swinging "
                         f"{swing_degrees:g} deg, {frames} frames, keyframe every {step}",
                         sequence, *_polygon_arrays(polygons), step)


def bar_twist(step, keyframe_count=5, twist_degrees=360.0):
    """Captured case: the blend_examples bar twisting from 0 to twist_degrees at constant speed."""
    examples = load_make_examples()
    positions, polygons, _ = examples.twisted_bar()
    frames = frame_count(keyframe_count, step)
    sequence = [examples.twist(positions, angle) for angle in np.radians(twist_degrees) * np.arange(frames) / (frames - 1)]
    return captured_case("bar_twist", f"bar twisting 0 -> {twist_degrees:g} deg, {frames} frames, keyframe every {step}",
                         sequence, *_polygon_arrays(polygons), step, large_turn=twist_degrees > 180.0)


def all_cases(datasets_root, frames_per_segment, capture_step, quick=False):
    """Every case of the run: the datasets (quick: the smallest only), the examples and the captured motions."""
    cases = dataset_cases(datasets_root, frames_per_segment)
    if quick and cases:
        cases = [min(cases, key=lambda case: case.keyframes.shape[1])]
    if load_make_examples() is not None:
        cases += [example_case("column", frames_per_segment),
                  example_case("twisted_bar", frames_per_segment, large_turn=True),   # twists by 270 degrees
                  column_swing(capture_step), bar_twist(capture_step)]
    return cases
