"""Bad input raises ValueError naming the problem (never a crash or a silent wrong answer), and the
core's exceptions arrive as ValueError (std::invalid_argument) and RuntimeError (std::runtime_error)."""

import re

import numpy as np
import pytest

import procedural_meshes
import shape_manifold as sm


@pytest.fixture
def mesh():
    return procedural_meshes.cloth(3, 4)


@pytest.fixture
def topology(mesh):
    return mesh.topology()


@pytest.fixture
def features(topology, mesh):
    return sm.mesh_features(topology, mesh.positions)


def raises_value_error(message):
    return pytest.raises(ValueError, match=re.escape(message))


# Topology construction ------------------------------------------------------------------------------

def test_triangle_index_out_of_range():
    with raises_value_error("uses vertex index 3, outside [0, 3)"):
        sm.MeshTopology.from_triangles(3, [[0, 1, 3]])
    with raises_value_error("uses vertex index -1, outside [0, 3)"):
        sm.MeshTopology.from_triangles(3, [[0, 1, -1]])


def test_int64_index_beyond_int32_is_refused_not_wrapped():
    wrapping = 2**32 + 1  # would become the valid index 1 if cast to int32
    with raises_value_error(f"triangles holds {wrapping} at flat position 2, outside the int32 range"):
        sm.MeshTopology.from_triangles(3, np.array([[0, 2, wrapping]], dtype=np.int64))
    with raises_value_error("corner_vertices holds a value above 2**63"):
        sm.MeshTopology.from_polygons(3, np.array([0, 1, 2**63 + 1], dtype=np.uint64), [3])


def test_triangles_of_wrong_shape_or_dtype():
    with raises_value_error("triangles must have shape (#F, 3), got (1, 4)"):
        sm.MeshTopology.from_triangles(4, [[0, 1, 2, 3]])
    with raises_value_error("triangles must have shape (#F, 3), got (3,)"):
        sm.MeshTopology.from_triangles(3, [0, 1, 2])
    with raises_value_error("triangles must hold integers, got float64"):
        sm.MeshTopology.from_triangles(3, [[0.0, 1.0, 2.0]])


def test_polygon_with_fewer_than_three_corners():
    with raises_value_error("polygon 1 has 2 corners; a face needs at least 3"):
        sm.MeshTopology.from_polygons(4, [0, 1, 2, 2, 3], [3, 2])


def test_polygon_sizes_not_matching_the_corners():
    with raises_value_error("polygon sizes add up to 6 corners but 5 corner indices were given"):
        sm.MeshTopology.from_polygons(5, [0, 1, 2, 3, 4], [3, 3])


def test_polygon_using_a_vertex_twice_and_empty_meshes():
    with raises_value_error("polygon 0 uses vertex 1 twice"):
        sm.MeshTopology.from_polygons(4, [0, 1, 2, 1], [4])
    with raises_value_error("a mesh needs at least one face"):
        sm.MeshTopology.from_polygons(3, np.zeros(0, dtype=np.int32), np.zeros(0, dtype=np.int32))
    with raises_value_error("a mesh needs at least one vertex"):
        sm.MeshTopology.from_triangles(0, np.zeros((0, 3), dtype=np.int32))


def test_polygon_arrays_must_be_flat():
    with raises_value_error("corner_vertices must have shape (#corners,), got (1, 3)"):
        sm.MeshTopology.from_polygons(3, [[0, 1, 2]], [3])


# Features -------------------------------------------------------------------------------------------

def test_positions_of_wrong_shape(topology, mesh):
    V = len(mesh.positions)
    with raises_value_error(f"positions must have shape (#V, 3) = ({V}, 3), got ({V}, 2)"):
        sm.mesh_features(topology, mesh.positions[:, :2])
    with raises_value_error(f"positions must have shape (#V, 3) = ({V}, 3), got ({V - 1}, 3)"):
        sm.mesh_features(topology, mesh.positions[1:])
    with raises_value_error(f"positions must have shape (#V, 3) = ({V}, 3), got ({3 * V},)"):
        sm.mesh_features(topology, mesh.positions.ravel())


def test_positions_of_non_real_dtype(topology, mesh):
    with raises_value_error("positions must hold real numbers (float32 or float64), got complex128"):
        sm.mesh_features(topology, mesh.positions.astype(complex))
    with raises_value_error("positions must hold real numbers (float32 or float64), got bool"):
        sm.mesh_features(topology, mesh.positions > 0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates(topology, mesh, features, bad):
    positions = mesh.positions.copy()
    positions[4, 1] = bad
    with raises_value_error("positions row 4 holds a NaN or infinite value"):
        sm.mesh_features(topology, positions)
    poses = np.stack([mesh.positions, positions])
    with raises_value_error("pose 1 holds a NaN or infinite coordinate"):
        sm.pose_features(topology, poses)
    with raises_value_error("reference row 4 holds a NaN or infinite value"):
        sm.reconstruct_mesh(topology, features, positions)
    broken = features.copy()
    broken[0] = bad
    with raises_value_error("feature vector holds a NaN or infinite value"):
        sm.reconstruct_mesh(topology, broken, mesh.positions)


def test_poses_with_another_vertex_count(topology, mesh):
    V = len(mesh.positions)
    with raises_value_error(f"poses must have shape (n, #V, 3) = (n, {V}, 3), got (2, {V - 1}, 3)"):
        sm.pose_features(topology, np.stack([mesh.positions[1:]] * 2))
    with raises_value_error(f"poses must have shape (n, #V, 3) = (n, {V}, 3), got ({V}, 3)"):
        sm.pose_features(topology, mesh.positions)
    with raises_value_error("pose_features needs at least one pose"):
        sm.pose_features(topology, np.zeros((0, V, 3)))


def test_dihedral_angle_of_a_missing_edge(topology, mesh):
    with raises_value_error(f"edge {topology.edge_count} is outside [0, {topology.edge_count})"):
        sm.dihedral_angle(topology, mesh.positions, topology.edge_count)


# Reconstruction -------------------------------------------------------------------------------------

def test_features_of_wrong_length(topology, mesh, features):
    E2 = 2 * topology.edge_count
    with raises_value_error(f"features must have shape (2#E,) = ({E2},), got ({E2 - 1},)"):
        sm.Reconstructor(topology).reconstruct(features[1:], mesh.positions)
    with raises_value_error(f"features must have shape (2#E,) = ({E2},), got ({E2 - 1},)"):
        sm.shell_energy(topology, mesh.positions, features[1:])
    with raises_value_error(f"features must have shape (2#E,) = ({E2},), got (1, {E2})"):
        sm.reconstruct_mesh(topology, features[None], mesh.positions)


def test_reference_with_wrong_rows(topology, mesh, features):
    V = len(mesh.positions)
    with raises_value_error(f"reference must have shape (#V, 3) = ({V}, 3), got ({V + 1}, 3)"):
        sm.Reconstructor(topology).reconstruct(features, np.vstack([mesh.positions, [0.0, 0.0, 0.0]]))


def test_sequence_inputs_must_agree(topology, mesh, features):
    V, E2 = len(mesh.positions), 2 * topology.edge_count
    reconstructor = sm.Reconstructor(topology)
    frames = np.stack([features] * 3)
    references = np.stack([mesh.positions] * 3)
    with raises_value_error(f"references must have shape (m, #V, 3) = (3, {V}, 3), got (2, {V}, 3)"):
        sm.reconstruct_sequence(reconstructor, frames, references[:2])
    with raises_value_error(f"features must have shape (m, 2#E) = (m, {E2}), got (3, {E2 - 2})"):
        sm.reconstruct_sequence(reconstructor, frames[:, 2:], references)
    with raises_value_error("threads must be >= 0"):
        sm.reconstruct_sequence(reconstructor, frames, references, threads=-1)


def test_polygons_from_empty_lists_are_no_faces_not_floats():
    with raises_value_error("a mesh needs at least one face"):
        sm.MeshTopology.from_polygons(4, [], [])
    with raises_value_error("corner_vertices must hold integers, got float64"):
        sm.MeshTopology.from_polygons(3, [0.0, 1.0, 2.0], [3])


def test_options_out_of_range_are_refused_naming_the_field(topology):
    with raises_value_error("ReconstructionOptions.max_shell_iterations must be >= 0, got -1"):
        sm.Reconstructor(topology, sm.ReconstructionOptions(max_shell_iterations=-1))
    with raises_value_error("ReconstructionOptions.shell_tolerance must be finite and >= 0, got nan"):
        sm.Reconstructor(topology, sm.ReconstructionOptions(shell_tolerance=np.nan))
    with raises_value_error("ReconstructionOptions.bending_weight must be finite and >= 0, got inf"):
        sm.Reconstructor(topology, sm.ReconstructionOptions(bending_weight=np.inf))
    with raises_value_error("ReconstructionOptions.misfit_scale must be finite and >= 0, got -1"):
        sm.Reconstructor(topology, sm.ReconstructionOptions(misfit_scale=-1.0))
    with raises_value_error("ReconstructionOptions.area_weight must be finite and >= 0, got -1"):
        sm.Reconstructor(topology, sm.ReconstructionOptions(area_weight=-1.0))


def test_negative_target_lengths_are_refused_naming_the_edge(topology, mesh, features):
    E = topology.edge_count
    negative = features.copy()
    negative[E + 2] = -1.0
    with raises_value_error(f"feature vector entry {E + 2} (the target length of edge 2) is -1; lengths must be >= 0"):
        sm.reconstruct_mesh(topology, negative, mesh.positions)


@pytest.mark.parametrize("call", [lambda t, f, x: sm.reconstruct_mesh(t, f, x), lambda t, f, x: sm.shell_energy(t, x, f)])
def test_target_lengths_too_large_to_compute_with_are_refused_naming_the_edge(topology, mesh, features, call):
    E = topology.edge_count
    huge = features.copy()
    huge[E:] = 1e200
    huge[E + 4] = 1e201
    with raises_value_error(f"feature vector entry {E + 4} (the target length of edge 4) is 1e+201, too large"):
        call(topology, huge, mesh.positions)


def test_coordinates_too_large_to_compute_with_are_named(topology, mesh):
    huge = mesh.positions.copy()
    huge[3, 0] = 1e80
    with raises_value_error("positions row 3 holds 1e+80, too large to compute with (magnitude above 1e+30)"):
        sm.mesh_features(topology, huge)
    with raises_value_error("positions row 3 holds 1e+80, too large to compute with"):
        sm.dihedral_angle(topology, huge, 0)
    with raises_value_error("pose 1 positions row 3 holds 1e+80, too large to compute with"):
        sm.pose_features(topology, np.stack([mesh.positions, huge]))
    huge[3, 0] = 1e160
    with raises_value_error("bounding_box_diagonal: points row 3 holds 1e+160, too large to compute with"):
        sm.bounding_box_diagonal(huge)


def test_a_blender_key_clamped_to_float32_max_is_named_by_its_coordinates(mesh):
    poses = np.stack([mesh.positions, procedural_meshes.bend(mesh.positions, 0.8),
                      procedural_meshes.bend(mesh.positions, -0.6)])
    poses[1, 5, 2] = 3.4028234663852886e38  # what Blender stores for a coordinate that overflowed
    with raises_value_error("keyframes row 1 holds 3.40282e+38, too large to compute with"):
        sm.ShapeManifold(mesh.topology(), poses)


def test_bad_options_are_refused_by_the_reconstructor(topology, mesh):
    V = len(mesh.positions)
    with raises_value_error(f"placement weights must be {V} finite non-negative values"):
        sm.Reconstructor(topology, sm.ReconstructionOptions(placement_weights=np.ones(V - 1)))
    negative = np.ones(V)
    negative[0] = -1.0
    with raises_value_error(f"placement weights must be {V} finite non-negative values"):
        sm.Reconstructor(topology, sm.ReconstructionOptions(placement_weights=negative))
    with raises_value_error("min_relative_height must lie in (0, 0.5)"):
        sm.Reconstructor(topology, sm.ReconstructionOptions(min_relative_height=0.5))
    with raises_value_error("threads must be 0, 1 or 2, got 3"):
        sm.Reconstructor(topology, sm.ReconstructionOptions(threads=3))
    with raises_value_error("placement_weights must have shape (#V,), got (2, 2)"):
        sm.ReconstructionOptions(placement_weights=np.ones((2, 2)))
    with raises_value_error("bending weight must be finite and >= 0"):
        sm.shell_energy(topology, mesh.positions, sm.mesh_features(topology, mesh.positions), bending_weight=-1.0)
    with raises_value_error("area weight must be finite and >= 0"):
        sm.shell_energy(topology, mesh.positions, sm.mesh_features(topology, mesh.positions), area_weight=np.nan)


# Rigid alignment ------------------------------------------------------------------------------------

def test_alignment_inputs_must_agree(topology, mesh):
    points = mesh.positions
    with raises_value_error(f"target must have shape (n, 3) = ({len(points)}, 3), got ({len(points) - 1}, 3)"):
        sm.fit_rigid_motion(points, points[1:])
    with raises_value_error(f"weights must have shape (n,) = ({len(points)},), got (3,)"):
        sm.fit_rigid_motion(points, points, weights=[1.0, 1.0, 1.0])
    with raises_value_error(f"rows holds index {len(points)} at position 1, outside [0, {len(points)})"):
        sm.fit_rigid_motion(points, points, rows=[0, len(points)])
    with raises_value_error("rows must list at least one row"):
        sm.fit_rigid_motion(points, points, rows=np.zeros(0, dtype=int))
    with raises_value_error(f"b must have shape (n, 3) = ({len(points)}, 3), got (2, 3)"):
        sm.max_distance_after_alignment(points, points[:2])
    with raises_value_error(f"reference must have shape (#V, 3) = ({len(points)}, 3), got (2, 3)"):
        sm.align_pieces(topology, points, points[:2])


# Files and exception translation ---------------------------------------------------------------------

def test_reading_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError) as missing:
        sm.read_mesh(tmp_path / "missing.obj")
    assert missing.value.filename == str(tmp_path / "missing.obj")
    (tmp_path / "folder.obj").mkdir()   # there, but no mesh in it
    with raises_value_error(f"{tmp_path / 'folder.obj'}: "):
        sm.read_mesh(tmp_path / "folder.obj")
    (tmp_path / "mesh.stl").write_text("solid")
    with raises_value_error("unknown mesh format '.stl'"):
        sm.read_mesh(tmp_path / "mesh.stl")
    bad_face = tmp_path / "bad_face.obj"
    bad_face.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
    with raises_value_error(f"{bad_face}: line 4: face uses vertex 3, outside [0, 3)"):
        sm.read_mesh(bad_face)
    zero = tmp_path / "zero.obj"
    zero.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")
    with raises_value_error(f"{zero}: line 4: face corner '0' uses vertex 0, which OBJ does not have (indices start at 1"):
        sm.read_mesh(zero)


def test_writing_bad_polygons_is_refused_before_writing(tmp_path, mesh):
    target = tmp_path / "out.obj"
    with raises_value_error("polygon sizes add up to"):
        sm.write_obj(target, mesh.positions, mesh.corner_vertices[:-1], mesh.polygon_sizes)
    with raises_value_error("outside [0,"):
        sm.write_obj(target, mesh.positions[:3], mesh.corner_vertices, mesh.polygon_sizes)
    assert not target.exists()


def test_core_runtime_error_becomes_runtime_error(tmp_path, mesh):
    with pytest.raises(RuntimeError, match="cannot write the file"):
        sm.write_obj(tmp_path / "no_such_folder" / "out.obj", mesh.positions, mesh.corner_vertices,
                     mesh.polygon_sizes)


def test_core_invalid_argument_becomes_value_error_with_the_core_message():
    # This message is the core's own (mesh_topology.cpp), not the bindings'.
    with pytest.raises(ValueError) as raised:
        sm.MeshTopology.from_polygons(3, [0, 1, 2], [3, 0])
    assert type(raised.value) is ValueError
    assert "polygon 1 has 0 corners" in str(raised.value)


def test_huge_path_coordinates_are_refused_instead_of_hanging():
    with pytest.raises(ValueError, match="too large to compute with"):
        sm.InterpolatingSpline([[0.0, 0.0], [1e155, 0.0]])
    spline = sm.InterpolatingSpline([[0.0, 0.0], [1e99, 0.0]])   # large but computable
    assert np.isfinite(spline.length)
    with pytest.raises(ValueError, match="too large"):
        spline.append([0.0, -1e200])


def test_non_finite_weights_never_give_nan_shapes(mesh):
    poses = np.stack([mesh.positions, procedural_meshes.bend(mesh.positions, 0.8),
                      procedural_meshes.bend(mesh.positions, -0.6)])
    manifold = sm.ShapeManifold(mesh.topology(), poses)
    for bad in ([np.nan, 0.5, 0.5], [np.inf, 0.0, 0.0]):
        with pytest.raises(ValueError, match="NaN or infinite"):
            manifold.features_for(bad)
        with pytest.raises(ValueError, match="NaN or infinite"):
            manifold.reference_for(bad)


def test_blend_weights_must_sum_to_one(mesh):
    poses = np.stack([mesh.positions, procedural_meshes.bend(mesh.positions, 0.8),
                      procedural_meshes.bend(mesh.positions, -0.6)])
    manifold = sm.ShapeManifold(mesh.topology(), poses)
    for bad in ([0.5, 0.2, 0.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]):
        for call in (manifold.features_for, manifold.reference_for, manifold.preview_weights):
            with pytest.raises(ValueError, match="must sum to 1"):
                call(bad)
    with pytest.raises(ValueError, match="row 1 sum to"):
        manifold.sample_weights(np.array([[0.2, 0.3, 0.5], [0.2, 0.3, 0.6]]))


def test_rigid_fits_refuse_nan_and_negative_weights(mesh, topology):
    source = mesh.positions.copy()
    with_nan = source.copy()
    with_nan[2, 1] = np.nan
    with pytest.raises(ValueError, match="NaN or infinite"):
        sm.fit_rigid_motion(with_nan, source)
    for weights in (np.full(len(source), -1.0), np.full(len(source), np.nan)):
        with pytest.raises(ValueError, match="finite and non-negative"):
            sm.fit_rigid_motion(source, source, weights)
    with pytest.raises(ValueError, match="NaN or infinite"):
        sm.align_pieces(topology, source.copy(), with_nan)
