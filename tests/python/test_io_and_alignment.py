"""Mesh files (read_mesh, write_obj) and rigid fits (fit_rigid_motion, align_pieces, error measures)."""

import struct

import numpy as np
import pytest

import procedural_meshes
import shape_manifold as sm


def test_obj_round_trip_is_lossless_and_keeps_order(tmp_path, ngon_prism):
    path = tmp_path / "prism.obj"
    sm.write_obj(path, ngon_prism.positions, ngon_prism.corner_vertices, ngon_prism.polygon_sizes)
    positions, corners, sizes = sm.read_mesh(path)
    assert corners.dtype == np.int32 and sizes.dtype == np.int32 and positions.dtype == np.float64
    np.testing.assert_array_equal(corners, ngon_prism.corner_vertices)
    np.testing.assert_array_equal(sizes, ngon_prism.polygon_sizes)
    np.testing.assert_array_equal(positions, ngon_prism.positions)  # every digit a double needs is written
    assert sm.read_mesh(str(path))[0].shape == positions.shape  # str paths too


def test_write_obj_refuses_what_it_cannot_write_faithfully(tmp_path, ngon_prism):
    path = tmp_path / "nan.obj"
    positions = ngon_prism.positions.copy()
    positions[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        sm.write_obj(path, positions, ngon_prism.corner_vertices, ngon_prism.polygon_sizes)
    assert not path.exists()
    with pytest.raises(RuntimeError, match="/dev/full: writing failed"):   # a full disk
        sm.write_obj("/dev/full", ngon_prism.positions, ngon_prism.corner_vertices, ngon_prism.polygon_sizes)


def test_reads_off_and_ascii_and_binary_ply(tmp_path):
    positions = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.5], [0.0, 1.0, 0.0]])
    (tmp_path / "quad.off").write_text("OFF\n4 2 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in positions) +
                                       "3 0 1 2\n3 0 2 3\n")
    header = "ply\nformat {}\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n" \
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    (tmp_path / "ascii.ply").write_text(header.format("ascii 1.0") + "".join(f"{x} {y} {z}\n" for x, y, z in positions)
                                        + "4 0 1 2 3\n")
    binary = header.format("binary_little_endian 1.0").encode() + struct.pack("<12f", *positions.ravel()) + \
        struct.pack("<B4i", 4, 0, 1, 2, 3)
    (tmp_path / "binary.PLY").write_bytes(binary)  # the extension is matched in any case
    expected_polygons = {"quad.off": ([0, 1, 2, 0, 2, 3], [3, 3]), "ascii.ply": ([0, 1, 2, 3], [4]),
                         "binary.PLY": ([0, 1, 2, 3], [4])}
    for name, (corners, sizes) in expected_polygons.items():
        read_positions, read_corners, read_sizes = sm.read_mesh(tmp_path / name)
        np.testing.assert_allclose(read_positions, positions, err_msg=name)
        np.testing.assert_array_equal(read_corners, corners, err_msg=name)
        np.testing.assert_array_equal(read_sizes, sizes, err_msg=name)


def test_fit_rigid_motion_recovers_a_known_motion(icosphere):
    rotation = procedural_meshes.random_rotation(11)
    translation = np.array([0.5, -2.0, 3.0])
    target = icosphere.positions @ rotation.T + translation
    motion = sm.fit_rigid_motion(icosphere.positions, target)
    np.testing.assert_allclose(motion.rotation, rotation, atol=1e-12)
    np.testing.assert_allclose(motion.translation, translation, atol=1e-12)
    np.testing.assert_allclose(motion.apply(icosphere.positions), target, atol=1e-12)
    assert np.linalg.det(motion.rotation) == pytest.approx(1.0)
    assert "RigidMotion(rotation=" in repr(motion)


def test_fit_uses_only_the_weighted_or_listed_rows(icosphere):
    source = icosphere.positions
    target = source @ procedural_meshes.random_rotation(2).T
    corrupted = target.copy()
    corrupted[::2] += 1.0  # even rows are wrong
    odd = np.arange(1, len(source), 2)
    by_rows = sm.fit_rigid_motion(source, corrupted, rows=odd)
    by_weights = sm.fit_rigid_motion(source, corrupted, weights=(np.arange(len(source)) % 2).astype(float))
    for motion in (by_rows, by_weights):
        np.testing.assert_allclose(motion.apply(source), target, atol=1e-12)
    identity = sm.fit_rigid_motion(source, corrupted, weights=np.zeros(len(source)))
    np.testing.assert_array_equal(identity.rotation, np.eye(3))
    np.testing.assert_array_equal(sm.RigidMotion().translation, np.zeros(3))


def test_fit_onto_a_mirror_image_stays_a_proper_rotation(icosphere):
    mirrored = icosphere.positions * [-1.0, 1.0, 1.0]
    motion = sm.fit_rigid_motion(icosphere.positions, mirrored)
    assert np.linalg.det(motion.rotation) == pytest.approx(1.0)


def test_align_pieces_moves_each_piece_and_keeps_the_input(two_pieces):
    topology = two_pieces.topology()
    pieces = topology.vertex_piece
    reference = two_pieces.positions.copy()
    reference[pieces == 0] = reference[pieces == 0] @ procedural_meshes.random_rotation(4).T + [1.0, 0.0, 0.0]
    reference[pieces == 1] = reference[pieces == 1] @ procedural_meshes.random_rotation(9).T - [0.0, 2.0, 0.0]
    original = two_pieces.positions.copy()
    aligned = sm.align_pieces(topology, two_pieces.positions, reference)
    np.testing.assert_allclose(aligned, reference, atol=1e-12)
    np.testing.assert_array_equal(two_pieces.positions, original)


def test_align_pieces_puts_loose_vertices_on_the_reference(loose_vertex_mesh):
    topology = loose_vertex_mesh.topology()
    reference = loose_vertex_mesh.positions + 1.0
    reference[-1] = [9.0, 9.0, 9.0]
    aligned = sm.align_pieces(topology, loose_vertex_mesh.positions, reference)
    np.testing.assert_array_equal(aligned[-1], reference[-1])
    np.testing.assert_allclose(aligned[:-1], reference[:-1], atol=1e-12)


def test_error_measures(icosphere):
    moved = icosphere.positions @ procedural_meshes.random_rotation(6).T + 4.0
    assert sm.max_distance_after_alignment(icosphere.positions, moved) < 1e-12
    dented = moved.copy()
    dented[10] += [0.0, 0.0, 0.2]
    assert 0.1 < sm.max_distance_after_alignment(icosphere.positions, dented) < 0.2
    assert sm.bounding_box_diagonal(procedural_meshes.cube().positions) == pytest.approx(np.sqrt(3.0))
    assert sm.bounding_box_diagonal(np.zeros((0, 3))) == 0.0
