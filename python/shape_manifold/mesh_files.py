"""Keyframes read from mesh files: the files of a set (named ones, or a folder's in name order) and
their poses with the one connectivity they share, as the command line and scripts take them."""

import os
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


class ObjFrames:
    """Writes frames as the keyframe OBJ file they come from with its vertices moved. Every line but the
    positions and the normals stays as it is: objects, groups, materials (`mtllib`, pointed at from the
    output folder), smoothing groups, texture coordinates, a vertex's colour after its position. Normals
    are made again in each frame: the corners of a vertex whose normals in the file are the same (one
    `vn` line, or several alike, as exporters that write a normal per corner give them) share the mean of
    the normals of their faces, weighted by their angles there, so edges the file has hard stay hard and
    smooth ones smooth."""

    @classmethod
    def of(cls, path, corner_vertices, polygon_sizes, folder):
        """The writer of frames into `folder` (str or pathlib.Path) like the keyframe at `path`, whose
        read_mesh() polygons are (corner_vertices, polygon_sizes); None where path is no OBJ or its lines
        do not give those polygons (frames are then written plain). Raises OSError if path cannot be read."""
        path = pathlib.Path(path)
        if path.suffix.lower() != ".obj":
            return None
        lines = path.read_text(encoding="utf-8", errors="surrogateescape").splitlines()
        parsed = _ObjLines(path.parent, pathlib.Path(folder))
        for line in lines:
            parsed.add(line)
        if not parsed.gives(corner_vertices, polygon_sizes):
            return None
        return cls(parsed, np.asarray(corner_vertices), np.asarray(polygon_sizes))

    def __init__(self, parsed, corner_vertices, polygon_sizes):
        self._parts = parsed.parts                      # str, or range of vertices, or NORMALS where they go
        self._tails = parsed.vertex_tails               # what follows each vertex's position on its line
        self._corner_normal = np.asarray(parsed.corner_normal, dtype=np.int64)   # normal of each corner, -1 none
        self._normal_count = parsed.normal_count
        self._corners = corner_vertices
        self._corner_polygon = np.repeat(np.arange(len(polygon_sizes)), polygon_sizes)
        self._polygon_starts = np.cumsum(polygon_sizes) - polygon_sizes
        ends = self._polygon_starts + polygon_sizes - 1
        self._next_corner = np.arange(len(corner_vertices)) + 1        # round each polygon
        self._next_corner[ends] = self._polygon_starts
        self._previous_corner = np.arange(len(corner_vertices)) - 1
        self._previous_corner[self._polygon_starts] = ends

    # Bytes of a `v` or `vn` line of three shortest round-trip doubles, at most.
    LINE_BYTES = 64

    def frame_bytes(self):
        """About how many bytes a frame takes (at most a LINE_BYTES per vertex and normal, the rest as read)."""
        text = sum(len(part.encode("utf-8", "surrogateescape")) for part in self._parts if isinstance(part, str))
        return text + sum(len(tail) for tail in self._tails) + self.LINE_BYTES * (len(self._tails) + self._normal_count)

    def write(self, path, positions):
        """Writes (#V, 3) positions in the file's lines to path; raises ValueError for a NaN or infinite
        coordinate, OSError if the file cannot be written."""
        positions = np.asarray(positions, dtype=np.float64)
        if not np.isfinite(positions).all():
            raise ValueError(f"{path}: positions hold a NaN or infinite coordinate, which OBJ cannot hold faithfully")
        vertices = [f"v {x!r} {y!r} {z!r}{tail}\n" for (x, y, z), tail in zip(positions.tolist(), self._tails)]
        normals = "".join(f"vn {x!r} {y!r} {z!r}\n" for x, y, z in self._normals(positions).tolist())
        with open(path, "w", encoding="utf-8", errors="surrogateescape") as file:
            for part in self._parts:
                file.write(part if isinstance(part, str) else normals if part is NORMALS else
                           "".join(vertices[part.start:part.stop]))

    def _normals(self, positions):
        """(normal count, 3) unit normals of the frame at positions: each the sum of the unit normals
        (Newell's) of the faces whose corners name it, weighted by the angle of each corner, as Blender
        makes them (Thuermer and Wuethrich 1998)."""
        corner_points = positions[self._corners]
        area = np.add.reduceat(np.cross(corner_points, corner_points[self._next_corner]), self._polygon_starts, axis=0)
        face = unit(area)[self._corner_polygon]
        ahead = corner_points[self._next_corner] - corner_points
        behind = corner_points[self._previous_corner] - corner_points
        angle = np.arctan2(np.linalg.norm(np.cross(ahead, behind), axis=1), np.einsum("ij,ij->i", ahead, behind))
        named = self._corner_normal >= 0
        weighted = face[named] * angle[named, None]
        normals = np.column_stack([np.bincount(self._corner_normal[named], weighted[:, axis], self._normal_count)
                                   for axis in range(3)]).reshape(-1, 3)
        return unit(normals)


def unit(vectors):
    """(k, 3) vectors scaled to length 1; those of length 0 (a face of no area) become +z."""
    lengths = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.where(lengths > 0.0, vectors / np.where(lengths > 0.0, lengths, 1.0), [0.0, 0.0, 1.0])


NORMALS = object()
"""Where ObjFrames writes a frame's normals: before the first face."""


class _ObjLines:
    """An OBJ file's lines taken apart for ObjFrames, one at a time (add()), as read_mesh() reads them."""

    def __init__(self, source_folder, output_folder):
        self.source_folder, self.output_folder = source_folder, output_folder
        self.parts, self.vertex_tails = [], []
        self.corner_normal, self.corner_vertices, self.polygon_sizes = [], [], []
        self.normal_count = 0
        self._normal_ids = {}          # (vertex, the file's normal) -> the normal written for them
        self._file_normals = []        # each `vn` line's normal as read (its text where it is no normal)
        self._faces_begun = False

    def add(self, line):
        fields = line.split("#", 1)[0].split()
        tag = fields[0] if fields else ""
        if tag == "v" and len(fields) >= 4:
            self._add_vertex(line, fields)
        elif tag == "vn":
            try:
                self._file_normals.append(tuple(float(value) for value in fields[1:4]))
            except ValueError:
                self._file_normals.append(line)
        elif tag == "f":
            self._add_face(fields[1:])
        elif tag == "mtllib":
            self._text(self._material_libraries(line) + "\n")
        else:
            self._text(line + "\n")

    def gives(self, corner_vertices, polygon_sizes):
        """Whether the faces read are those polygons, corner by corner."""
        return (np.array_equal(np.asarray(self.corner_vertices, dtype=np.int64), np.asarray(corner_vertices)) and
                np.array_equal(np.asarray(self.polygon_sizes, dtype=np.int64), np.asarray(polygon_sizes)))

    def _text(self, text):
        if self.parts and isinstance(self.parts[-1], str):
            self.parts[-1] += text
        else:
            self.parts.append(text)

    def _add_vertex(self, line, fields):
        code = line.split("#", 1)
        # What follows the position (a colour, a weight, a comment) stays on the line.
        after_position = code[0].split(None, 4)[4] if len(fields) > 4 else ""
        comment = "#" + code[1] if len(code) > 1 else ""
        self.vertex_tails.append((" " + after_position.strip() if after_position.strip() else "") +
                                 (" " + comment if comment else ""))
        index = len(self.vertex_tails) - 1
        if self.parts and isinstance(self.parts[-1], range) and self.parts[-1].stop == index:
            self.parts[-1] = range(self.parts[-1].start, index + 1)
        else:
            self.parts.append(range(index, index + 1))

    def _add_face(self, corners):
        if not self._faces_begun:
            self._faces_begun = True
            self.parts.append(NORMALS)
        written = []
        for corner in corners:
            vertex, _, rest = corner.partition("/")
            texture, _, normal = rest.partition("/")
            try:
                number = int(vertex)
                index = number - 1 if number > 0 else len(self.vertex_tails) + number
                normal_line = (None if not normal else int(normal) - 1 if int(normal) > 0
                               else len(self._file_normals) + int(normal))
            except ValueError:
                index, normal_line = -1, None     # read_mesh() refuses such a corner; gives() then fails
            self.corner_vertices.append(index)
            if normal_line is None:
                self.corner_normal.append(-1)
                written.append(vertex + ("/" + texture if texture else ""))
                continue
            known = 0 <= normal_line < len(self._file_normals)
            value = self._file_normals[normal_line] if known else ("line", normal_line)
            new = self._normal_ids.setdefault((index, value), len(self._normal_ids))
            self.normal_count = len(self._normal_ids)
            self.corner_normal.append(new)
            written.append(f"{vertex}/{texture}/{new + 1}")
        self.polygon_sizes.append(len(corners))
        self._text("f " + " ".join(written) + "\n")

    def _material_libraries(self, line):
        """The `mtllib` line with each library named from the output folder, where the frames are."""
        names = line.split("#", 1)[0].split(None, 1)[1:] or [""]
        whole = names[0].strip()
        libraries = [whole] if (self.source_folder / whole).is_file() else whole.split()
        moved = []
        for name in libraries:
            target = os.path.abspath(self.source_folder / name)
            try:
                moved.append(pathlib.Path(os.path.relpath(target, os.path.abspath(self.output_folder))).as_posix())
            except ValueError:            # another drive: no relative path
                moved.append(pathlib.Path(target).as_posix())
        return "mtllib " + " ".join(moved)
