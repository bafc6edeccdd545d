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


def topology_notes(report):
    """Sentences for the user on what of a mesh (its TopologyReport) the frames treat apart, which are still
    made: edges of three or more faces, edges where a non-orientable piece closes, vertices on no face."""
    kinds = [(report.non_manifold_edge_count, "edge(s) of three or more faces (duplicated faces, fins)",
              "no bending is kept across them"),
             (report.seam_edge_count, "edge(s) where a non-orientable piece closes", "no bending is kept across them"),
             (report.loose_vertex_count, "vertex(es) on no face", "they follow the keys' vertex blend")]
    return [f"the mesh has {count} {what}: {effect}" for count, what, effect in kinds if count]


def texture_coordinates(path, corner_count):
    """(uvs (k, 2) float64, corner_uvs (corner_count,) int) of an OBJ file's texture coordinates (its `vt`
    lines, and each face corner's `v/vt` index), in the order read_mesh() gives the polygons' corners; None
    where the file is no OBJ, has no texture coordinates, or a corner has none (then there is no UV layout
    to keep)."""
    path = pathlib.Path(path)
    if path.suffix.lower() != ".obj":
        return None
    uvs, corner_uvs = [], []
    with open(path, encoding="utf-8", errors="replace") as file:
        for number, line in enumerate(file, 1):
            fields = line.split("#", 1)[0].split()
            try:
                if fields[:1] == ["vt"]:
                    uvs.append((float(fields[1]), float(fields[2])))
                elif fields[:1] == ["f"]:
                    for corner in fields[1:]:
                        parts = corner.split("/")
                        if len(parts) < 2 or not parts[1]:
                            return None
                        index = int(parts[1])
                        corner_uvs.append(index - 1 if index > 0 else len(uvs) + index)
            except (IndexError, ValueError):
                raise ValueError(f"{path}: line {number} ({line.strip()!r}): a texture coordinate needs 2 numbers, a "
                                 "corner's vt index an integer") from None
    corner_uvs = np.asarray(corner_uvs, dtype=np.int64)
    if not uvs or len(corner_uvs) != corner_count or corner_uvs.min() < 0 or corner_uvs.max() >= len(uvs):
        return None
    return np.asarray(uvs, dtype=np.float64), corner_uvs


class TexturedObj:
    """Writes frames as OBJ files that keep a keyframe's UV layout (texture_coordinates()): the positions,
    then the `vt` lines and the faces with their `v/vt` indices, which are the same in every frame and made
    once."""

    def __init__(self, uvs, corner_uvs, corner_vertices, polygon_sizes):
        self.uvs, self.corner_uvs = uvs, corner_uvs   # (k, 2) and (#corners,), as texture_coordinates() gives them
        lines = [f"vt {u!r} {v!r}" for u, v in uvs.tolist()]
        offset = 0
        for size in np.asarray(polygon_sizes).tolist():
            corners = zip(corner_vertices[offset:offset + size].tolist(), corner_uvs[offset:offset + size].tolist())
            lines.append("f " + " ".join(f"{vertex + 1}/{uv + 1}" for vertex, uv in corners))
            offset += size
        self._faces = "\n".join(lines) + "\n"

    def write(self, path, positions):
        """Writes (#V, 3) positions with the layout to path; raises OSError if the file cannot be written."""
        positions = np.asarray(positions, dtype=np.float64)
        if not np.isfinite(positions).all():
            raise ValueError(f"{path}: positions hold a NaN or infinite coordinate, which OBJ cannot hold faithfully")
        with open(path, "w", encoding="utf-8") as file:
            file.write("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in positions.tolist()))
            file.write(self._faces)
