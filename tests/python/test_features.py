"""Features of poses: dihedral angles and lengths, their invariances, unwrapping, and input layouts."""

import numpy as np
import pytest

import procedural_meshes
import shape_manifold as sm


def edge_lengths(topology, positions):
    a, b = topology.edges.T
    return np.linalg.norm(positions[b] - positions[a], axis=1)


def test_features_are_angles_then_lengths(procedural_mesh):
    topology = procedural_mesh.topology()
    features = sm.mesh_features(topology, procedural_mesh.positions)
    E = topology.edge_count
    assert features.shape == (2 * E,) and features.dtype == np.float64
    np.testing.assert_allclose(features[E:], edge_lengths(topology, procedural_mesh.positions), rtol=1e-14)
    not_interior = topology.edge_kinds != int(sm.EdgeKind.Interior)
    assert np.all(features[:E][not_interior] == 0.0)
    assert np.all(np.abs(features[:E]) <= np.pi)


def test_dihedral_angle_matches_the_features(quad_torus):
    topology = quad_torus.topology()
    features = sm.mesh_features(topology, quad_torus.positions)
    angles = [sm.dihedral_angle(topology, quad_torus.positions, e) for e in range(topology.edge_count)]
    np.testing.assert_array_equal(angles, features[:topology.edge_count])


def test_convex_outward_sphere_has_positive_angles_and_flat_cloth_zero():
    sphere = procedural_meshes.icosphere(2, bump=0.0)
    angles = sm.mesh_features(sphere.topology(), sphere.positions)[:sphere.topology().edge_count]
    assert np.all(angles > 0.0)
    cloth = procedural_meshes.cloth()
    flat = cloth.positions * [1.0, 1.0, 0.0]
    topology = cloth.topology()
    np.testing.assert_allclose(sm.mesh_features(topology, flat)[:topology.edge_count], 0.0, atol=1e-12)


def test_hinge_angle_is_the_signed_fold_angle():
    # Two right triangles on the edge (0, 1) along x, normals +z when flat. Folding the second one
    # away from the normals (down) makes a convex ridge: a positive angle; folding it up, negative.
    fold = np.radians(60.0)
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -np.cos(fold), -np.sin(fold)]])
    topology = sm.MeshTopology.from_triangles(4, [[0, 1, 2], [1, 0, 3]])
    (edge,) = topology.interior_edges
    assert sm.dihedral_angle(topology, positions, edge) == pytest.approx(fold, abs=1e-12)
    positions[3, 2] *= -1.0
    assert sm.dihedral_angle(topology, positions, edge) == pytest.approx(-fold, abs=1e-12)


def test_features_are_invariant_under_rigid_motion_and_lengths_scale(icosphere):
    topology = icosphere.topology()
    features = sm.mesh_features(topology, icosphere.positions)
    moved = icosphere.positions @ procedural_meshes.random_rotation(1).T + [3.0, -2.0, 0.5]
    np.testing.assert_allclose(sm.mesh_features(topology, moved), features, atol=1e-12)
    scaled = sm.mesh_features(topology, 2.5 * icosphere.positions)
    E = topology.edge_count
    np.testing.assert_allclose(scaled[:E], features[:E], atol=1e-12)
    np.testing.assert_allclose(scaled[E:], 2.5 * features[E:], rtol=1e-14)


def test_pose_features_stack_mesh_features(cloth):
    topology = cloth.topology()
    poses = np.stack([procedural_meshes.bend(cloth.positions, amount) for amount in (0.0, 0.5, 1.0)])
    stacked = sm.pose_features(topology, poses)
    assert stacked.shape == (3, 2 * topology.edge_count)
    for pose, features in zip(poses, stacked):
        np.testing.assert_allclose(features, sm.mesh_features(topology, pose), atol=1e-12)


def test_pose_features_unwrap_angles_near_pi_across_poses():
    # One hinge folded almost shut, once to each side of pi: wrapped angles near +pi and -pi.
    topology = sm.MeshTopology.from_triangles(4, [[0, 1, 2], [1, 0, 3]])
    (edge,) = topology.interior_edges

    def hinge(fold):
        return np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -np.cos(fold), -np.sin(fold)]])

    poses = np.stack([hinge(np.radians(178.0)), hinge(np.radians(182.0))])
    wrapped = [sm.mesh_features(topology, pose)[edge] for pose in poses]
    assert abs(wrapped[0] - wrapped[1]) > np.radians(350.0)  # opposite ends of (-pi, pi]
    unwrapped = sm.pose_features(topology, poses)[:, edge]
    assert abs(unwrapped[0] - unwrapped[1]) == pytest.approx(np.radians(4.0), abs=1e-9)


def test_float32_input_is_accepted(icosphere):
    topology = icosphere.topology()
    expected = sm.mesh_features(topology, icosphere.positions)
    single = sm.mesh_features(topology, icosphere.positions.astype(np.float32))
    assert single.dtype == np.float64
    np.testing.assert_allclose(single, expected, atol=1e-5)
    stacked = sm.pose_features(topology, icosphere.positions[None].astype(np.float32))
    np.testing.assert_allclose(stacked[0], expected, atol=1e-5)


def test_non_contiguous_and_fortran_order_input_give_the_same_features(icosphere):
    topology = icosphere.topology()
    expected = sm.mesh_features(topology, icosphere.positions)
    padded = np.zeros((len(icosphere.positions), 6))
    padded[:, ::2] = icosphere.positions
    np.testing.assert_array_equal(sm.mesh_features(topology, padded[:, ::2]), expected)
    np.testing.assert_array_equal(sm.mesh_features(topology, np.asfortranarray(icosphere.positions)), expected)
    np.testing.assert_array_equal(sm.mesh_features(topology, icosphere.positions.tolist()), expected)
