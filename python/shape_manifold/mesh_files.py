"""Keyframes read from mesh files: the files of a set (named ones, or a folder's in name order) and
their poses with the one connectivity they share, as the command line and scripts take them."""

import pathlib

import numpy as np

from ._native import MeshTopology, read_mesh

MESH_SUFFIXES = (".obj", ".off", ".ply")
"""File types read_mesh() reads, the ones a folder of keyframes is listed by."""


def keyframe_files(paths):
    """The keyframe files of paths (a list of str or pathlib.Path, or one of them), or the mesh files of one
    folder in name order, hidden files (names starting with a dot) left out.

    Raises ValueError for an empty folder, a missing file or two files of the same name (without suffix).
    """
    paths = [pathlib.Path(paths)] if isinstance(paths, (str, pathlib.PurePath)) else [pathlib.Path(p) for p in paths]
    if not paths:
        raise ValueError("no keyframe files given")
    if len(paths) == 1 and paths[0].is_dir():
        folder = paths[0]
        paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in MESH_SUFFIXES and not p.name.startswith("."))
        if not paths:
            raise ValueError(f"{folder} holds no {', '.join(MESH_SUFFIXES)} files")
    for path in paths:
        if path.is_dir():
            raise ValueError(f"{path} is a folder: give one folder of keyframes, or keyframe files")
        if not path.is_file():
            raise ValueError(f"{path}: no such file")
    names = [p.stem for p in paths]
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise ValueError(f"keyframe names must be unique, repeated: {', '.join(duplicates)}")
    return paths


def read_keyframes(paths):
    """(MeshTopology, keyframes (n, #V, 3), corner_vertices, polygon_sizes) of the mesh files paths.

    Every file must share the first one's vertex count and polygons; raises ValueError naming the file
    that does not, RuntimeError or ValueError as read_mesh() for a file it cannot read.
    """
    paths = [pathlib.Path(path) for path in paths]
    positions, corners, sizes = read_mesh(str(paths[0]))
    keyframes = [positions]
    for path in paths[1:]:
        other, other_corners, other_sizes = read_mesh(str(path))
        if other.shape != positions.shape or not (np.array_equal(other_corners, corners) and np.array_equal(other_sizes, sizes)):
            raise ValueError(f"{path}: its vertices or faces differ from {paths[0]}; keyframes must share one connectivity")
        keyframes.append(other)
    topology = MeshTopology.from_polygons(len(positions), corners, sizes)
    return topology, np.stack(keyframes), corners, sizes
