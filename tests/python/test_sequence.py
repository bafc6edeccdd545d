"""reconstruct_sequence: the same frames as reconstructing one by one, deterministic, any thread count."""

import numpy as np
import pytest

import procedural_meshes
import shape_manifold as sm

FRAMES = 8


def blend_sequence(mesh):
    """FRAMES blends from the rest pose to a strong bend: (features (m, 2E), references (m, V, 3))."""
    topology = mesh.topology()
    poses = np.stack([mesh.positions, procedural_meshes.bend(mesh.positions, 1.5)])
    keyframes = sm.pose_features(topology, poses)
    weights = np.linspace(0.0, 1.0, FRAMES)
    features = np.outer(1.0 - weights, keyframes[0]) + np.outer(weights, keyframes[1])
    references = (1.0 - weights)[:, None, None] * poses[0] + weights[:, None, None] * poses[1]
    return topology, features, references


def one_by_one(reconstructor, features, references):
    """Positions (m, V, 3) and reports of successive reconstruct() calls on one reconstructor
    (warm-starting from frame to frame, as a bake would)."""
    frames = [reconstructor.reconstruct(f, r) for f, r in zip(features, references)]
    return np.stack([positions for positions, _ in frames]), [report for _, report in frames]


@pytest.mark.parametrize("threads", [1, 2, 0])
def test_fast_sequence_equals_frame_by_frame(cloth, threads):
    topology, features, references = blend_sequence(cloth)
    reconstructor = sm.Reconstructor(topology)
    positions, reports = sm.reconstruct_sequence(reconstructor, features, references, threads=threads)
    assert positions.shape == references.shape
    assert len(reports) == FRAMES and all(isinstance(report, sm.ReconstructionReport) for report in reports)
    expected, _ = one_by_one(sm.Reconstructor(topology), features, references)
    diagonal = sm.bounding_box_diagonal(references.reshape(-1, 3))
    assert np.abs(positions - expected).max() <= 1e-6 * diagonal


def test_accurate_sequence_on_one_thread_equals_frame_by_frame(cloth):
    topology, features, references = blend_sequence(cloth)
    options = sm.ReconstructionOptions(mode=sm.ReconstructionMode.Accurate)
    positions, reports = sm.reconstruct_sequence(sm.Reconstructor(topology, options), features, references, threads=1)
    expected, expected_reports = one_by_one(sm.Reconstructor(topology, options), features, references)
    diagonal = sm.bounding_box_diagonal(references.reshape(-1, 3))
    assert np.abs(positions - expected).max() <= 1e-6 * diagonal
    assert [r.energy for r in reports] == pytest.approx([r.energy for r in expected_reports], rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("mode", [sm.ReconstructionMode.Fast, sm.ReconstructionMode.Accurate], ids=lambda m: m.name)
def test_sequence_is_deterministic(icosphere, mode):
    topology, features, references = blend_sequence(icosphere)
    reconstructor = sm.Reconstructor(topology, sm.ReconstructionOptions(mode=mode))
    first, first_reports = sm.reconstruct_sequence(reconstructor, features, references, threads=2)
    second, second_reports = sm.reconstruct_sequence(reconstructor, features, references, threads=2)
    np.testing.assert_array_equal(first, second)
    assert [r.energy for r in first_reports] == [r.energy for r in second_reports]


def test_sequence_leaves_the_prototype_cold(cloth):
    topology, features, references = blend_sequence(cloth)
    options = sm.ReconstructionOptions(mode=sm.ReconstructionMode.Accurate)
    prototype = sm.Reconstructor(topology, options)
    sm.reconstruct_sequence(prototype, features, references, threads=1)
    _, report = prototype.reconstruct(features[-1], references[-1])
    assert not report.warm_started  # the workers used copies of its warm state


def test_sequence_ends_match_the_keyframes(quad_torus):
    topology, features, references = blend_sequence(quad_torus)
    positions, _ = sm.reconstruct_sequence(sm.Reconstructor(topology), features, references)
    diagonal = sm.bounding_box_diagonal(references[0])
    for frame in (0, FRAMES - 1):
        assert sm.max_distance_after_alignment(positions[frame], references[frame]) <= 1e-6 * diagonal
