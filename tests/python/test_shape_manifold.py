"""The shape manifold end to end from Python: keyframes -> weights -> frames, and its errors."""

import threading

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm

SEGMENTS = 20


def twisted_keyframes(degrees):
    topology = sm.MeshTopology.from_triangles(4 * (SEGMENTS + 1), pm.bar_triangles(SEGMENTS, True))
    return topology, np.stack([pm.twisted_bar(SEGMENTS, d) for d in degrees])


def test_keyframe_points_reproduce_their_keyframes():
    topology, keyframes = twisted_keyframes([0, 90, 200, 300])
    manifold = sm.ShapeManifold(topology, keyframes)
    frames, reports = manifold.sample(manifold.keyframe_points)
    diagonal = sm.bounding_box_diagonal(keyframes[0])
    for j, frame in enumerate(frames):
        assert sm.max_distance_after_alignment(frame, keyframes[j]) <= 1e-6 * diagonal
        assert np.allclose(manifold.weights_at(manifold.keyframe_points[j]), np.eye(4)[j], atol=1e-9)
    assert len(reports) == 4


def test_no_frames_asked_for_gives_no_frames_by_weights_as_by_points():
    topology, keyframes = twisted_keyframes([0, 90, 200, 300])
    manifold = sm.ShapeManifold(topology, keyframes)
    by_points, points_reports = manifold.sample(np.zeros((0, 2)))
    by_weights, weights_reports = manifold.sample_weights(np.zeros((0, 4)))
    assert by_points.shape == by_weights.shape == (0, topology.vertex_count, 3)
    assert points_reports == weights_reports == []


def test_weights_blend_features_and_references():
    topology, keyframes = twisted_keyframes([0, 120, 240])
    manifold = sm.ShapeManifold(topology, keyframes)
    weights = manifold.weights_at(manifold.keyframe_points.mean(axis=0))
    assert weights.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(manifold.features_for(weights), weights @ manifold.features)
    assert np.allclose(manifold.reference_for(weights), np.tensordot(weights, keyframes, axes=1))


def test_a_computed_layout_is_relaxed_where_its_domain_folds_unless_the_options_say_raw():
    topology, keyframes = twisted_keyframes([0, 60, 120, 180, 240, 300])
    raw = sm.ShapeManifold(topology, keyframes, sm.ShapeManifoldOptions(relax_layout=False))
    relaxed = sm.ShapeManifold(topology, keyframes)
    assert sm.ShapeManifoldOptions().relax_layout is True
    np.testing.assert_array_equal(relaxed.control_triangles, raw.control_triangles)
    drawing = sm.relax_layout(raw.keyframe_points, raw.control_triangles)
    blends = [(1 - a) * raw.keyframe_points + a * drawing for a in (0.0, 0.25, 0.5, 0.75, 1.0)]
    assert any(np.abs(blend - relaxed.keyframe_points).max() < 1e-12 for blend in blends)
    assert relaxed.domain.folded_triangle_count == 0
    assert relaxed.domain.least_area_ratio >= 1e-3
    assert raw.domain.least_area_ratio < 0.0 < raw.domain.folded_triangle_count


def test_a_path_through_the_keyframes_passes_every_keyframe():
    topology, keyframes = twisted_keyframes([0, 100, 200, 300])
    options = sm.ShapeManifoldOptions(reconstruction=sm.ReconstructionOptions(mode=sm.ReconstructionMode.Fast))
    manifold = sm.ShapeManifold(topology, keyframes, options)
    path = sm.InterpolatingSpline(manifold.keyframe_points[[0, 2, 1, 3]])
    samples = path.sample_per_segment(4)
    frames, _ = manifold.sample(samples)
    assert frames.shape == (len(samples), len(keyframes[0]), 3)
    diagonal = sm.bounding_box_diagonal(keyframes[0])
    for point_index, keyframe in zip(range(0, len(samples), 4), [0, 2, 1, 3]):
        assert sm.max_distance_after_alignment(frames[point_index], keyframes[keyframe]) <= 1e-6 * diagonal


def test_preview_is_the_fast_shape_at_a_point():
    topology, keyframes = twisted_keyframes([0, 100, 200, 300])
    options = sm.ShapeManifoldOptions(reconstruction=sm.ReconstructionOptions(mode=sm.ReconstructionMode.Fast))
    manifold = sm.ShapeManifold(topology, keyframes, options)
    point = manifold.keyframe_points[:2].mean(axis=0)
    preview, report = manifold.preview(point)
    sampled, _ = manifold.sample(point[None, :], threads=1)
    assert np.allclose(preview, sampled[0], atol=1e-9)
    assert report.max_relative_length_error < 0.05


def test_preview_called_from_four_threads_at_once_gives_the_serial_shapes():
    topology, keyframes = twisted_keyframes([0, 100, 200, 300])
    manifold = sm.ShapeManifold(topology, keyframes)
    points = [manifold.keyframe_points[j % 4] * (1 - t) + manifold.keyframe_points[(j + 1) % 4] * t
              for j in range(4) for t in (0.25, 0.5)]
    serial = [manifold.preview(point)[0] for point in points]
    concurrent = [None] * len(points)
    start = threading.Barrier(4)

    def work(first):
        start.wait()
        for i in range(first, len(points), 4):
            concurrent[i] = manifold.preview(points[i])[0]

    workers = [threading.Thread(target=work, args=(first,)) for first in range(4)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    diagonal = sm.bounding_box_diagonal(keyframes[0])
    for got, expected in zip(concurrent, serial):
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * diagonal)


@pytest.mark.parametrize("keyframes, message", [
    (lambda k: k[:2], "at least 3 keyframes"),
    (lambda k: np.stack([k[0], k[1], k[1]]), "identical|duplicate|same"),
    (lambda k: np.where(np.arange(k.size).reshape(k.shape) == 7, np.nan, k), "NaN"),
])
def test_bad_keyframes_raise_value_error(keyframes, message):
    topology, poses = twisted_keyframes([0, 90, 180])
    with pytest.raises(ValueError, match=message):
        sm.ShapeManifold(topology, keyframes(poses))


def test_degenerate_or_mismatched_keyframe_points_raise_value_error():
    topology, poses = twisted_keyframes([0, 90, 180])
    with pytest.raises(ValueError, match="collinear|line"):
        sm.ShapeManifold(topology, poses, keyframe_points=[[0, 0], [1, 1], [2, 2]])
    with pytest.raises(ValueError, match="keyframe_points"):
        sm.ShapeManifold(topology, poses, keyframe_points=[[0, 0], [1, 0]])


def test_reconstruction_mode_follows_the_choice_and_automatic_is_fast_mode():
    assert sm.reconstruction_mode("FAST") == sm.ReconstructionMode.Fast
    assert sm.reconstruction_mode("accurate") == sm.ReconstructionMode.Accurate
    for automatic in ("AUTO", "auto"):  # accurate mode's patches snap between frames: never the default
        assert sm.reconstruction_mode(automatic) == sm.ReconstructionMode.Fast
    with pytest.raises(ValueError, match="must be 'auto', 'accurate' or 'fast', got 'best'"):
        sm.reconstruction_mode("best")


def local_shape_keys(mesh):
    """Shape keys that bend one end of a cloth each, as face keys move brows or mouth only: (keys (4, #V, 3),
    flags of the vertices that no key moves, nor any of their neighbours)."""
    rest = mesh.positions
    x = rest[:, 0]
    lift_left = np.where(x < x.min() + 0.25 * np.ptp(x), 0.3 * (x.min() + 0.25 * np.ptp(x) - x) + 0.05, 0.0)
    lift_right = np.where(x > x.max() - 0.25 * np.ptp(x), 0.2 * (x - x.max() + 0.25 * np.ptp(x)) + 0.05, 0.0)
    left, right = rest.copy(), rest.copy()
    left[:, 2] += lift_left
    right[:, 2] += lift_right
    keys = np.stack([rest, left, right, left + right - rest])
    still = (lift_left == 0) & (lift_right == 0)
    edges = mesh.topology().edges
    moving_edge = ~(still[edges[:, 0]] & still[edges[:, 1]])
    untouched = still.copy()
    untouched[edges[moving_edge].ravel()] = False
    return keys, untouched


def test_what_no_shape_key_moves_stays_in_every_frame_unless_the_options_say_not():
    mesh = pm.cloth(8, 16)
    keys, untouched = local_shape_keys(mesh)
    assert untouched.sum() > 10
    sequence = sm.KeyframeSequence(4, [0, 1, 2, 3], False)
    weights = sequence.weights_along(sequence.parameters_per_segment(6))
    assert sm.ShapeManifoldOptions().hold_still_vertices
    held, _ = sm.ShapeManifold(mesh.topology(), keys).sample_weights(weights)
    free, _ = sm.ShapeManifold(mesh.topology(), keys, sm.ShapeManifoldOptions(hold_still_vertices=False)).sample_weights(weights)
    diagonal = sm.bounding_box_diagonal(keys[0])
    assert np.abs(held[:, untouched] - keys[0][untouched]).max() <= 1e-9 * diagonal
    assert np.abs(free[:, untouched] - keys[0][untouched]).max() >= 1e-4 * diagonal, "unheld, they should sway here"
    assert np.abs(free - held).max() <= 0.1 * diagonal, "holding moved the frames far"


def cut_open(triangles, positions, at):
    """The bar cut open along z = at, as a glTF import splits a mesh at its UV seams: the triangles above
    get copies of the vertices they share with those below. Returns (triangles, copied vertex of each copy)."""
    above = positions[triangles].mean(axis=1)[:, 2] > at
    shared = np.intersect1d(triangles[above].ravel(), triangles[~above].ravel())
    copy_of = np.arange(len(positions))
    copy_of[shared] = len(positions) + np.arange(len(shared))
    cut = triangles.copy()
    cut[above] = copy_of[triangles[above]]
    return cut, shared


def test_a_mesh_cut_open_at_a_seam_gives_the_frames_of_the_whole_mesh_with_every_copy_on_its_vertex():
    triangles = pm.bar_triangles(SEGMENTS)
    keys = np.stack([pm.twisted_bar(SEGMENTS, degrees) for degrees in (0, 120, 250)])
    cut, copied = cut_open(triangles, keys[0], 5.0)
    cut_keys = np.concatenate([keys, keys[:, copied]], axis=1)
    whole = sm.ShapeManifold(sm.MeshTopology.from_triangles(keys.shape[1], triangles), keys)
    opened = sm.ShapeManifold(sm.MeshTopology.from_triangles(cut_keys.shape[1], cut), cut_keys)
    assert opened.topology.report.piece_count == 2 and opened.welded_topology.report.piece_count == 1
    assert opened.seam_vertex_count == len(copied) > 0 and whole.seam_vertex_count == 0
    weights = np.array([[0.5, 0.5, 0.0], [0.1, 0.3, 0.6]])
    frames, _ = opened.sample_weights(weights)
    assert frames.shape == (2, cut_keys.shape[1], 3)
    np.testing.assert_array_equal(frames[:, len(keys[0]):], frames[:, copied])
    np.testing.assert_allclose(frames[:, :len(keys[0])], whole.sample_weights(weights)[0], atol=1e-9)
