"""Features -> mesh through Python: round trips, placement, options and reports, fast vs accurate."""

import threading

import numpy as np
import pytest

import procedural_meshes
import shape_manifold as sm
from repository_paths import DATASET_POSE_COUNTS

ROUND_TRIP_TOLERANCE = 1e-6  # of the pose's bounding-box diagonal
MODES = [sm.ReconstructionMode.Fast, sm.ReconstructionMode.Accurate]


def relative_error(positions, pose):
    return sm.max_distance_after_alignment(positions, pose) / sm.bounding_box_diagonal(pose)


def rigidly_moved(positions, seed):
    return positions @ procedural_meshes.random_rotation(seed).T + [1.5, -0.5, 2.0]


@pytest.mark.parametrize("mode", MODES, ids=lambda mode: mode.name)
def test_round_trip_of_every_procedural_family(procedural_mesh, mode):
    topology = procedural_mesh.topology()
    pose = procedural_meshes.bend(procedural_mesh.positions, 0.8)
    features = sm.mesh_features(topology, pose)
    reference = rigidly_moved(pose, seed=7)  # where the result must land
    positions, report = sm.Reconstructor(topology, sm.ReconstructionOptions(mode=mode)).reconstruct(features, reference)
    assert positions.shape == pose.shape and positions.dtype == np.float64
    assert relative_error(positions, pose) <= ROUND_TRIP_TOLERANCE
    assert np.abs(positions - reference).max() <= ROUND_TRIP_TOLERANCE * sm.bounding_box_diagonal(pose)
    assert report.max_relative_length_error <= 1e-6
    assert report.energy <= 1e-10


def test_round_trip_of_every_pose_of_every_dataset(dataset):
    name, poses, corners, sizes = dataset
    assert len(poses) == DATASET_POSE_COUNTS[name]
    topology = sm.MeshTopology.from_polygons(poses.shape[1], corners, sizes)
    features = sm.pose_features(topology, poses)  # as keyframes are prepared for blending
    reconstructor = sm.Reconstructor(topology)
    errors = [relative_error(reconstructor.reconstruct(row, pose)[0], pose) for row, pose in zip(features, poses)]
    worst = int(np.argmax(errors))
    assert errors[worst] <= ROUND_TRIP_TOLERANCE, f"{name} pose {worst}: error {errors[worst]:.2e} of the diagonal"


def test_float32_features_and_reference_are_accepted(icosphere):
    topology = icosphere.topology()
    features = sm.mesh_features(topology, icosphere.positions)
    expected, _ = sm.reconstruct_mesh(topology, features, icosphere.positions)
    single, _ = sm.reconstruct_mesh(topology, features.astype(np.float32), icosphere.positions.astype(np.float32))
    assert single.dtype == np.float64
    assert sm.max_distance_after_alignment(single, expected) <= 1e-5 * sm.bounding_box_diagonal(expected)


def test_loose_vertex_follows_the_reference_exactly(loose_vertex_mesh):
    topology = loose_vertex_mesh.topology()
    features = sm.mesh_features(topology, loose_vertex_mesh.positions)
    reference = loose_vertex_mesh.positions.copy()
    reference[-1] = [-7.25, 3.5, 0.125]  # the loose vertex is free: the features say nothing about it
    for mode in MODES:
        positions, _ = sm.reconstruct_mesh(topology, features, reference, sm.ReconstructionOptions(mode=mode))
        np.testing.assert_array_equal(positions[-1], reference[-1])


def test_non_manifold_mesh_reconstructs_and_reports_its_edge(non_manifold_fin):
    topology = non_manifold_fin.topology()
    assert topology.report.non_manifold_edge_count == 1
    pose = procedural_meshes.bend(non_manifold_fin.positions, 0.6)
    positions, report = sm.reconstruct_mesh(topology, sm.mesh_features(topology, pose), pose)
    assert relative_error(positions, pose) <= ROUND_TRIP_TOLERANCE
    assert report.max_relative_length_error <= 1e-6


def test_each_piece_is_placed_on_its_own_reference(two_pieces):
    topology = two_pieces.topology()
    features = sm.mesh_features(topology, two_pieces.positions)
    reference = two_pieces.positions.copy()
    pieces = topology.vertex_piece
    reference[pieces == 1] = rigidly_moved(reference[pieces == 1], seed=3)  # features cannot see this
    positions, _ = sm.reconstruct_mesh(topology, features, reference)
    np.testing.assert_allclose(positions, reference, atol=1e-9)


def test_placement_weights_choose_the_vertices_the_fit_follows(icosphere):
    topology = icosphere.topology()
    features = sm.mesh_features(topology, icosphere.positions)
    target = rigidly_moved(icosphere.positions, seed=5)
    reference = target.copy()
    ignored = np.arange(len(reference)) % 2 == 1
    reference[ignored] += np.random.default_rng(0).normal(scale=0.3, size=(ignored.sum(), 3))
    weights = np.where(ignored, 0.0, 1.0)
    options = sm.ReconstructionOptions(placement_weights=weights)
    positions, _ = sm.Reconstructor(topology, options).reconstruct(features, reference)
    np.testing.assert_allclose(positions, target, atol=1e-9)
    unweighted, _ = sm.Reconstructor(topology).reconstruct(features, reference)
    assert np.abs(unweighted - target).max() > 1e-3  # the noise does move an unweighted fit


def test_reconstruct_mesh_is_a_cold_reconstructor_call(cloth):
    topology = cloth.topology()
    poses = np.stack([procedural_meshes.bend(cloth.positions, amount) for amount in (0.3, 1.2)])
    features = sm.pose_features(topology, poses)
    blend, reference = features.mean(axis=0), poses.mean(axis=0)
    options = sm.ReconstructionOptions(mode=sm.ReconstructionMode.Accurate)
    one_shot, one_shot_report = sm.reconstruct_mesh(topology, blend, reference, options)
    cold, cold_report = sm.Reconstructor(topology, options).reconstruct(blend, reference, warm_start=False)
    np.testing.assert_array_equal(one_shot, cold)
    assert one_shot_report.energy == cold_report.energy


def in_threads(calls, threads=4):
    """Results of calls (argument-free functions) run by `threads` threads at once, in call order."""
    results = [None] * len(calls)
    start = threading.Barrier(threads)

    def work(first):
        start.wait()
        for i in range(first, len(calls), threads):
            results[i] = calls[i]()

    workers = [threading.Thread(target=work, args=(first,)) for first in range(threads)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    return results


@pytest.mark.parametrize("mode", MODES, ids=lambda mode: mode.name)
@pytest.mark.parametrize("size", [5, 29], ids=["36_vertices", "900_vertices"])
def test_one_reconstructor_called_from_four_threads_gives_the_serial_shapes(mode, size):
    cloth = procedural_meshes.cloth(size, size)
    topology = cloth.topology()
    poses = np.stack([cloth.positions, procedural_meshes.bend(cloth.positions, 1.5)])
    features = sm.pose_features(topology, poses)
    weights = np.linspace(0.0, 1.0, 8)
    reconstructor = sm.Reconstructor(topology, sm.ReconstructionOptions(mode=mode))
    calls = [lambda t=t: reconstructor.reconstruct((1 - t) * features[0] + t * features[1],
                                                   (1 - t) * poses[0] + t * poses[1], warm_start=False)[0]
             for t in weights]
    serial = [call() for call in calls]
    for concurrent, expected in zip(in_threads(calls), serial):
        np.testing.assert_allclose(concurrent, expected, rtol=0, atol=1e-12 * sm.bounding_box_diagonal(expected))


def blend_of_bent_cloth():
    cloth = procedural_meshes.cloth()
    topology = cloth.topology()
    poses = np.stack([cloth.positions, procedural_meshes.bend(cloth.positions, 1.5)])
    features = sm.pose_features(topology, poses)
    return topology, features.mean(axis=0), poses.mean(axis=0)


def test_accurate_mode_lowers_the_energy_of_a_blend():
    topology, blend, reference = blend_of_bent_cloth()
    fast, fast_report = sm.reconstruct_mesh(topology, blend, reference)
    accurate_options = sm.ReconstructionOptions(mode=sm.ReconstructionMode.Accurate)
    accurate, accurate_report = sm.reconstruct_mesh(topology, blend, reference, accurate_options)
    assert fast_report.energy > 0.0  # a blend is not exactly realisable
    assert accurate_report.energy <= fast_report.energy
    assert accurate_report.shell_iterations > 0 and accurate_report.converged
    assert fast_report.shell_iterations == 0
    # The reported energy is the shell energy of the returned positions.
    assert sm.shell_energy(topology, fast, blend) == pytest.approx(fast_report.energy, rel=1e-9)
    assert sm.shell_energy(topology, accurate, blend) == pytest.approx(accurate_report.energy, rel=1e-9)


def test_warm_start_is_reported_and_can_be_reset():
    topology, blend, reference = blend_of_bent_cloth()
    reconstructor = sm.Reconstructor(topology, sm.ReconstructionOptions(mode=sm.ReconstructionMode.Accurate))
    _, first = reconstructor.reconstruct(blend, reference)
    _, again = reconstructor.reconstruct(blend, reference)  # its own converged result beats the fast start
    assert not first.warm_started
    assert again.warm_started
    _, refused = reconstructor.reconstruct(blend, reference, warm_start=False)
    assert not refused.warm_started
    reconstructor.reset_warm_start()
    _, after_reset = reconstructor.reconstruct(blend, reference)
    assert not after_reset.warm_started


def test_options_keywords_fields_and_repr():
    defaults = sm.ReconstructionOptions()
    assert defaults.mode == sm.ReconstructionMode.Fast
    assert defaults.placement_weights.shape == (0,)
    options = sm.ReconstructionOptions(mode=sm.ReconstructionMode.Accurate, bending_weight=0.5, area_weight=4.0,
                                       max_shell_iterations=7, shell_tolerance=1e-6, min_relative_height=0.01,
                                       placement_weights=[1.0, 2.0, 0.0])
    assert (options.mode, options.bending_weight, options.max_shell_iterations) == (
        sm.ReconstructionMode.Accurate, 0.5, 7)
    assert (options.shell_tolerance, options.min_relative_height, options.area_weight) == (1e-6, 0.01, 4.0)
    np.testing.assert_array_equal(options.placement_weights, [1.0, 2.0, 0.0])
    options.bending_weight = 2.0
    options.max_shell_iterations = 3
    options.placement_weights = None
    assert (options.bending_weight, options.max_shell_iterations, options.placement_weights.size) == (2.0, 3, 0)
    options.area_weight = 0.0
    assert "mode=ReconstructionMode.Accurate" in repr(options) and "bending_weight=2.0" in repr(options)
    assert "area_weight=0.0" in repr(options) and defaults.area_weight > 0.0
    assert defaults.threads == 0 and sm.ReconstructionOptions(threads=1).threads == 1
    assert defaults.misfit_scale > 0.0 and "misfit_scale=0.0" in repr(sm.ReconstructionOptions(misfit_scale=0.0))
    with pytest.raises(TypeError):
        sm.ReconstructionOptions(sm.ReconstructionMode.Fast)  # keywords only


def test_reconstructor_options_and_topology_properties(cloth):
    topology = cloth.topology()
    reconstructor = sm.Reconstructor(topology, sm.ReconstructionOptions(max_shell_iterations=5))
    assert reconstructor.options.max_shell_iterations == 5
    copy = reconstructor.options
    copy.max_shell_iterations = 9  # a copy: the reconstructor keeps its options
    assert reconstructor.options.max_shell_iterations == 5
    np.testing.assert_array_equal(reconstructor.topology.edges, topology.edges)


def test_report_fields_and_repr(cloth):
    topology = cloth.topology()
    _, report = sm.reconstruct_mesh(topology, sm.mesh_features(topology, cloth.positions), cloth.positions)
    assert report.repaired_triangles == 0 and report.converged and not report.warm_started
    text = repr(report)
    assert text.startswith("ReconstructionReport(") and "max_relative_length_error=" in text


def test_accurate_mode_honours_max_shell_iterations():
    topology, blend, reference = blend_of_bent_cloth()
    options = sm.ReconstructionOptions(mode=sm.ReconstructionMode.Accurate, max_shell_iterations=1,
                                       shell_tolerance=1e-15)
    _, report = sm.reconstruct_mesh(topology, blend, reference, options)
    assert report.shell_iterations == 1
