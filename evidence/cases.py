"""The keyframe sequences the evidence run compares methods on (python3 -m evidence).

A Case is keyframes, their polygons, the order a sequence visits them (its path), the frames per
step and whether the sequence loops; a captured case also holds the true frames between its keyframes.
Three kinds:

  dataset   every pose set in a folder of mesh files (../shared/datasets/<set>), visited in file-name order
  example   the shape keys of blend_examples/make_examples.py (column, twisted bar), visited in key order
  captured  a motion known at every frame; every k-th frame is a keyframe, the rest are the truth: analytic
            ones (column swing, bar twist, column loop) and the captured horse gallop of the datasets
            (../shared/datasets/horse-gallop, one closed cycle: gallop_every3, _every4, _every6)
"""

import dataclasses
import importlib.util
import math
import pathlib

import numpy as np

import shape_manifold as sm
from shape_manifold.mesh_files import MESH_SUFFIXES

from . import REPOSITORY
from .blender_baselines import frame_count

EXAMPLES_SCRIPT = REPOSITORY / "blend_examples" / "make_examples.py"
GALLOP_FOLDER = "horse-gallop"
MOTION_FOLDERS = (GALLOP_FOLDER,)
GALLOP_STEPS = (3, 4, 6)
QUICK_GALLOP_STEP = 4


@dataclasses.dataclass(frozen=True)
class Case:
    """kind: "dataset", "example" or "captured"; keyframes (n, #V, 3) with names (n,); corner_vertices,
    polygon_sizes: the shared polygons; path: keyframe indices in visiting order; frames_per_segment m:
    frame i m shows keyframe path[i]; truth: (frame_count, #V, 3) true frames or None; large_turn: a
    part turns by more than 180 degrees along the path (known from how the motion was made: keyframes
    alone cannot tell a 270 degree turn from a 90 degree one the other way); closed: the sequence is a
    cycle, its last frame followed by frame 0 (P m frames instead of (P - 1) m + 1)."""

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
    closed: bool = False

    @property
    def frame_count(self):
        """(P - 1) m + 1 frames, or P m closed: the path's P keyframes with m frames a step."""
        return frame_count(len(self.path), self.frames_per_segment, self.closed)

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

    Raises ValueError as shape_manifold.read_keyframes() for unreadable or mismatched files.
    """
    files = sm.keyframe_files([pathlib.Path(folder)])
    _, keyframes, corners, sizes = sm.read_keyframes(files)
    names = tuple(path.stem for path in files)
    return Case(pathlib.Path(folder).name, "dataset", f"{len(files)} poses of {pathlib.Path(folder).name}, file-name order",
                keyframes, names, corners, sizes, np.arange(len(files)), frames_per_segment)


def dataset_cases(root, frames_per_segment):
    """A dataset_case() of every sub-folder of root holding mesh files, in name order ([] if root is absent),
    but the captured motions (MOTION_FOLDERS): their frames are a motion, not a set of poses."""
    root = pathlib.Path(root)
    if not root.is_dir():
        return []
    folders = sorted(p for p in root.iterdir() if p.is_dir() and p.name not in MOTION_FOLDERS
                     and any(f.suffix.lower() in MESH_SUFFIXES for f in p.iterdir()))
    return [dataset_case(folder, frames_per_segment) for folder in folders]


def gallop_name(step):
    """Name of the gallop case with a keyframe every step-th frame."""
    return f"gallop_every{step}"


def gallop_cases(root, steps=GALLOP_STEPS):
    """Captured cases of the horse gallop (root/horse-gallop, one closed cycle of frames in file-name order),
    keyframes every step-th frame for each of steps ([] if the folder is absent).

    Raises ValueError as shape_manifold.read_keyframes(), or if a step does not divide the frame count.
    """
    folder = pathlib.Path(root) / GALLOP_FOLDER
    if not folder.is_dir():
        return []
    files = sm.keyframe_files([folder])
    _, sequence, corners, sizes = sm.read_keyframes(files)
    names = tuple(path.stem for path in files)
    return [captured_case(gallop_name(step), f"horse gallop, {len(files)} captured frames of one cycle, keyframe every "
                          f"{step}", sequence, corners, sizes, step, closed=True, frame_names=names) for step in steps]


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


def captured_case(name, description, sequence, corners, sizes, step, large_turn=False, closed=False, frame_names=None):
    """Case whose keyframes are every step-th frame of the (F, #V, 3) sequence: (F - 1) % step == 0, or
    closed (a cycle, frame 0 after frame F - 1) F % step == 0; at least 3 keyframes. frame_names (F,)
    name the keyframes (default "frame <index>")."""
    sequence = np.asarray(sequence, dtype=np.float64)
    keyframe_count = len(sequence) // step if closed else (len(sequence) - 1) // step + 1
    if len(sequence) != frame_count(keyframe_count, step, closed) or keyframe_count < 3:
        raise ValueError(f"a captured sequence of {len(sequence)} frames{' (closed)' if closed else ''} does not split "
                         f"into steps of {step} with at least 3 keyframes")
    if frame_names is not None and len(frame_names) != len(sequence):
        raise ValueError(f"frame_names names {len(frame_names)} frames of a sequence of {len(sequence)}")
    frame_names = frame_names or tuple(f"frame {i}" for i in range(len(sequence)))
    return Case(name, "captured", description, sequence[::step], tuple(frame_names[::step]), corners, sizes,
                np.arange(keyframe_count), step, sequence, large_turn, closed)


def _turn_about_z(positions, angle):
    c, s = math.cos(angle), math.sin(angle)
    return positions @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def _swung_column(directions, bend_degrees):
    """((len(directions), #V, 3) the blend_examples column bent by bend_degrees towards each direction
    (radians about the vertical), corner_vertices, polygon_sizes)."""
    examples = load_make_examples()
    positions, polygons, _ = examples.column()
    sequence = [_turn_about_z(examples.bend(_turn_about_z(positions, -direction), math.radians(bend_degrees), "x"),
                              direction) for direction in directions]
    return (np.stack(sequence),) + _polygon_arrays(polygons)


def column_swing(step, keyframe_count=5, bend_degrees=100.0, swing_degrees=270.0):
    """Captured case: the blend_examples column bent by bend_degrees, its bend direction swinging round
    the vertical by swing_degrees at constant speed; keyframes every step-th frame."""
    frames = frame_count(keyframe_count, step)
    directions = np.radians(swing_degrees) * np.arange(frames) / (frames - 1)
    return captured_case("column_swing", f"column bent {bend_degrees:g} deg, bend direction swinging "
                         f"{swing_degrees:g} deg, {frames} frames, keyframe every {step}",
                         *_swung_column(directions, bend_degrees), step)


def column_loop(step, keyframe_count=4, bend_degrees=100.0):
    """Closed captured case: the column bent by bend_degrees, its bend direction going once round the
    vertical at constant speed, back to where it started; keyframes every step-th frame."""
    frames = frame_count(keyframe_count, step, closed=True)
    directions = 2.0 * np.pi * np.arange(frames) / frames
    return captured_case("column_loop", f"column bent {bend_degrees:g} deg, bend direction going once round "
                         f"(a cycle), {frames} frames, keyframe every {step}",
                         *_swung_column(directions, bend_degrees), step, closed=True)


def bar_twist(step, keyframe_count=5, twist_degrees=360.0):
    """Captured case: the blend_examples bar twisting from 0 to twist_degrees at constant speed."""
    examples = load_make_examples()
    positions, polygons, _ = examples.twisted_bar()
    frames = frame_count(keyframe_count, step)
    sequence = [examples.twist(positions, angle) for angle in np.radians(twist_degrees) * np.arange(frames) / (frames - 1)]
    return captured_case("bar_twist", f"bar twisting 0 -> {twist_degrees:g} deg, {frames} frames, keyframe every {step}",
                         sequence, *_polygon_arrays(polygons), step, large_turn=twist_degrees > 180.0)


def all_cases(datasets_root, frames_per_segment, capture_step, quick=False):
    """Every case of the run: the datasets (quick: the smallest only), the gallop (quick: keyframes every
    QUICK_GALLOP_STEP-th frame only), the examples and the analytic captured motions."""
    cases = dataset_cases(datasets_root, frames_per_segment)
    if quick and cases:
        cases = [min(cases, key=lambda case: case.keyframes.shape[1])]
    cases += gallop_cases(datasets_root, (QUICK_GALLOP_STEP,) if quick else GALLOP_STEPS)
    if load_make_examples() is not None:
        cases += [example_case("column", frames_per_segment),
                  example_case("twisted_bar", frames_per_segment, large_turn=True),   # twists by 270 degrees
                  column_swing(capture_step), bar_twist(capture_step), column_loop(capture_step)]
    return cases
