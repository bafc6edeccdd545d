"""mesh_files: the keyframe files of a set or a folder, and their poses with one shared connectivity."""

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm

LIFTS = {"b": 1.0, "a": 0.0, "c": 2.0}


@pytest.fixture
def pose_folder(tmp_path, quad_torus):
    for name, lift in LIFTS.items():
        sm.write_obj(str(tmp_path / f"{name}.obj"), quad_torus.positions + [0.0, 0.0, lift],
                     quad_torus.corner_vertices, quad_torus.polygon_sizes)
    (tmp_path / "notes.txt").write_text("not a mesh")
    return tmp_path


def test_a_folder_gives_its_mesh_files_in_name_order(pose_folder):
    assert [path.name for path in sm.keyframe_files([pose_folder])] == ["a.obj", "b.obj", "c.obj"]


def test_keyframes_keep_the_files_order_and_their_polygons(pose_folder, quad_torus):
    files = [pose_folder / "c.obj", pose_folder / "a.obj"]
    topology, keyframes, corners, sizes = sm.read_keyframes(files)
    assert keyframes.shape == (2, len(quad_torus.positions), 3)
    np.testing.assert_allclose(keyframes[0] - keyframes[1], np.broadcast_to([0.0, 0.0, 2.0], keyframes[0].shape),
                               atol=1e-6)
    np.testing.assert_array_equal(sizes, quad_torus.polygon_sizes)
    np.testing.assert_array_equal(corners, quad_torus.corner_vertices)
    assert topology.vertex_count == len(quad_torus.positions)


def test_files_of_another_connectivity_are_refused_by_name(pose_folder):
    cloth = pm.cloth()
    other = pose_folder / "other.obj"
    sm.write_obj(str(other), cloth.positions, cloth.corner_vertices, cloth.polygon_sizes)
    with pytest.raises(ValueError, match="other.obj.*share one connectivity"):
        sm.read_keyframes([pose_folder / "a.obj", other])


@pytest.mark.parametrize("names, message", [(["missing.obj"], "no such file"), (["a.obj", "sub/a.obj"], "unique")])
def test_bad_file_lists_say_what_is_wrong(pose_folder, names, message):
    (pose_folder / "sub").mkdir()
    (pose_folder / "sub" / "a.obj").write_text((pose_folder / "a.obj").read_text())
    with pytest.raises(ValueError, match=message):
        sm.keyframe_files([pose_folder / name for name in names])


def test_an_empty_folder_is_refused(tmp_path):
    with pytest.raises(ValueError, match="no .obj"):
        sm.keyframe_files([tmp_path])


def test_hidden_files_of_a_folder_are_no_keyframes(pose_folder):
    (pose_folder / ".a_copy.obj").write_text((pose_folder / "a.obj").read_text())
    (pose_folder / "._b.obj").write_bytes(b"\x00\x05\x16\x07")   # a macOS AppleDouble file
    assert [path.name for path in sm.keyframe_files([pose_folder])] == ["a.obj", "b.obj", "c.obj"]


def test_a_folder_or_files_may_be_given_as_strings(pose_folder):
    expected = sm.keyframe_files([pose_folder])
    assert sm.keyframe_files(str(pose_folder)) == expected
    assert sm.keyframe_files(pose_folder) == expected
    assert sm.keyframe_files([str(path) for path in expected]) == expected


@pytest.mark.parametrize("paths, message", [([], "no keyframe files"), ("FOLDERS", "is a folder")])
def test_no_files_or_two_folders_are_refused(pose_folder, paths, message):
    if paths == "FOLDERS":
        (pose_folder / "sub").mkdir()
        paths = [pose_folder, pose_folder / "sub"]
    with pytest.raises(ValueError, match=message):
        sm.keyframe_files(paths)


def textured_obj(path, positions, corner_vertices, polygon_sizes, uvs, corner_uvs, relative=False, normals=False):
    """Writes an OBJ with texture coordinates: `v/vt` corners (relative: negative vt indices; normals: `v/vt/vn`)."""
    lines = [f"v {x} {y} {z}" for x, y, z in positions] + [f"vt {u} {v}" for u, v in uvs]
    if normals:
        lines.append("vn 0 0 1")
    offset = 0
    for size in polygon_sizes:
        corners = []
        for vertex, uv in zip(corner_vertices[offset:offset + size], corner_uvs[offset:offset + size]):
            index = uv - len(uvs) if relative else uv + 1
            corners.append(f"{vertex + 1}/{index}" + ("/1" if normals else ""))
        lines.append("f " + " ".join(corners))
        offset += size
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("relative, normals", [(False, False), (True, False), (False, True)])
def test_texture_coordinates_are_read_in_corner_order_and_kept_by_the_frames_written(tmp_path, quad_torus, relative, normals):
    corners, sizes = quad_torus.corner_vertices, quad_torus.polygon_sizes
    rng = np.random.default_rng(5)
    uvs = rng.random((len(corners), 2))                  # a UV per corner: seams everywhere
    corner_uvs = rng.permutation(len(corners))
    source = tmp_path / "key.obj"
    textured_obj(source, quad_torus.positions, corners, sizes, uvs, corner_uvs, relative, normals)
    read_uvs, read_corner_uvs = sm.mesh_files.texture_coordinates(source, len(corners))
    np.testing.assert_allclose(read_uvs, uvs, rtol=1e-15)
    np.testing.assert_array_equal(read_corner_uvs, corner_uvs)
    frame = quad_torus.positions * 1.5 + 0.25
    written = tmp_path / "frame.obj"
    sm.mesh_files.ObjFrames.of(source, corners, sizes, tmp_path).write(written, frame)
    positions, frame_corners, frame_sizes = sm.read_mesh(str(written))
    np.testing.assert_array_equal(positions, frame)   # written to the last bit
    np.testing.assert_array_equal(frame_corners, corners)
    np.testing.assert_array_equal(frame_sizes, sizes)
    again_uvs, again_corner_uvs = sm.mesh_files.texture_coordinates(written, len(corners))
    np.testing.assert_array_equal(again_uvs[again_corner_uvs], uvs[corner_uvs])


def dressed_obj(path, mesh, shading):
    """Writes `mesh` as an OBJ a modelling program might: comments, a material library, an object, two groups
    with a material each, smoothing groups, a colour after each position, a UV per corner and normals, one
    per vertex (`shading` 'smooth'), one per face ('flat') or one per corner holding its vertex's ('per
    corner', smooth as exporters writing a normal per corner give it). Returns the lines that are neither
    positions, normals nor faces."""
    corners, sizes = mesh.corner_vertices, mesh.polygon_sizes
    header = ["# exported for a test", "mtllib looks.mtl", "o Dressed"]
    lines = header + [f"v {x!r} {y!r} {z!r} 0.5 0.25 1" for x, y, z in mesh.positions.tolist()]
    lines += [f"vt {c / len(corners)!r} 0.5" for c in range(len(corners))]
    normal_count = {"smooth": len(mesh.positions), "flat": len(sizes), "per corner": len(corners)}[shading]
    lines += [f"vn 0 0 {1 + (i if shading != 'per corner' else corners[i])}" for i in range(normal_count)]
    starts = np.cumsum(sizes) - sizes
    halves = [("g front", "usemtl skin", "s 1"), ("g back", "usemtl cloth", "s off")]
    kept = list(header)
    for face, (start, size) in enumerate(zip(starts.tolist(), sizes.tolist())):
        if face in (0, len(sizes) // 2):
            lines += halves[face > 0]
            kept += halves[face > 0]
        normal = {"smooth": lambda corner, vertex: vertex, "flat": lambda corner, vertex: face,
                  "per corner": lambda corner, vertex: corner}[shading]
        lines.append("f " + " ".join(f"{v + 1}/{c + 1}/{normal(c, v) + 1}"
                                     for c, v in enumerate(corners[start:start + size].tolist(), start)))
    path.write_text("\n".join(lines) + "\n")
    return kept


def angle_weighted_normals(positions, corners, sizes):
    """(#corners, 3) each polygon's unit normal (from its fan triangles' cross products) times the corner's
    angle (from the cosine of its sides)."""
    starts = np.cumsum(sizes) - sizes
    weighted = np.zeros((len(corners), 3))
    for start, size in zip(starts.tolist(), sizes.tolist()):
        ring = positions[corners[start:start + size]]
        normal = np.cross(ring[1:-1] - ring[0], ring[2:] - ring[0]).sum(axis=0)
        ahead, behind = np.roll(ring, -1, axis=0) - ring, np.roll(ring, 1, axis=0) - ring
        cosine = (ahead * behind).sum(axis=1) / np.linalg.norm(ahead, axis=1) / np.linalg.norm(behind, axis=1)
        weighted[start:start + size] = np.outer(np.arccos(np.clip(cosine, -1.0, 1.0)), normal / np.linalg.norm(normal))
    return weighted


def frame_normals(path):
    """(normals (k, 3), each corner's normal index) of an OBJ frame's `vn` lines and `v/vt/vn` corners."""
    normals, corner_normals = [], []
    for line in path.read_text().splitlines():
        fields = line.split()
        if fields[:1] == ["vn"]:
            normals.append([float(value) for value in fields[1:]])
        elif fields[:1] == ["f"]:
            corner_normals += [int(corner.split("/")[2]) - 1 for corner in fields[1:]]
    return np.asarray(normals), np.asarray(corner_normals)


@pytest.mark.parametrize("shading", ["smooth", "flat", "per corner"])
def test_obj_frames_keep_every_line_of_the_keyframe_and_make_its_normals_again(tmp_path, procedural_mesh, shading):
    mesh, corners, sizes = procedural_mesh, procedural_mesh.corner_vertices, procedural_mesh.polygon_sizes
    source = tmp_path / "keys" / "key.obj"
    source.parent.mkdir()
    (source.parent / "looks.mtl").write_text("newmtl skin\nnewmtl cloth\n")
    kept = dressed_obj(source, mesh, shading)
    frame = pm.bend(mesh.positions, 0.8) * 2.0
    written = tmp_path / "out" / "frame.obj"
    written.parent.mkdir()
    sm.mesh_files.ObjFrames.of(source, corners, sizes, written.parent).write(written, frame)
    positions, frame_corners, frame_sizes = sm.read_mesh(str(written))
    np.testing.assert_array_equal(positions, frame)
    np.testing.assert_array_equal(frame_corners, corners)
    np.testing.assert_array_equal(frame_sizes, sizes)
    lines = written.read_text().splitlines()
    other = [line for line in lines if line.split()[0] not in ("v", "vt", "vn", "f")]
    assert other == [line.replace("looks.mtl", "../keys/looks.mtl") for line in kept]
    assert all(line.endswith(" 0.5 0.25 1") for line in lines if line.startswith("v "))   # the colours
    source_faces = [line.split() for line in source.read_text().splitlines() if line.startswith("f ")]
    frame_faces = [line.split() for line in lines if line.startswith("f ")]
    assert [[c.rsplit("/", 1)[0] for c in face] for face in frame_faces] == \
        [[c.rsplit("/", 1)[0] for c in face] for face in source_faces]          # the UVs
    normals, corner_normals = frame_normals(written)
    weighted = angle_weighted_normals(frame, corners, sizes)
    if shading != "flat":
        expected = np.zeros((len(frame), 3))
        np.add.at(expected, corners, weighted)
        expected = expected[corners]
    else:
        expected = weighted
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(normals[corner_normals], expected, atol=1e-12)


def test_a_keyframe_that_is_no_obj_gives_no_obj_frames(tmp_path):
    off = tmp_path / "key.off"
    off.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    assert sm.mesh_files.ObjFrames.of(off, np.arange(3), np.array([3]), tmp_path) is None


def test_a_mesh_without_a_whole_uv_layout_has_none_and_a_malformed_one_is_named(tmp_path, quad_torus):
    corners, sizes = quad_torus.corner_vertices, quad_torus.polygon_sizes
    plain = tmp_path / "plain.obj"
    sm.write_obj(str(plain), quad_torus.positions, corners, sizes)
    assert sm.mesh_files.texture_coordinates(plain, len(corners)) is None
    partial = tmp_path / "partial.obj"
    textured_obj(partial, quad_torus.positions, corners, sizes, np.zeros((len(corners), 2)), np.arange(len(corners)))
    text = partial.read_text().replace("f 1/1 ", "f 1 ", 1)
    partial.write_text(text)
    assert sm.mesh_files.texture_coordinates(partial, len(corners)) is None
    assert sm.mesh_files.texture_coordinates(tmp_path / "any.off", len(corners)) is None
    broken = tmp_path / "broken.obj"
    broken.write_text("vt 0.5 half\n" + plain.read_text())
    with pytest.raises(ValueError, match=r"broken.obj: line \d+ \('vt 0.5 half'\)"):
        sm.mesh_files.texture_coordinates(broken, len(corners))
