"""Keyframes in the plane: compute_layout (LLE, Isomap, LTSA) and delaunay_triangulation."""

import re

import numpy as np
import pytest

import shape_manifold as sm

METHODS = [sm.LayoutMethod.LLE, sm.LayoutMethod.Isomap, sm.LayoutMethod.LTSA]


def raises_value_error(message):
    return pytest.raises(ValueError, match=re.escape(message))


def random_features(n=8, d=20, seed=0):
    return np.random.default_rng(seed).normal(size=(n, d))


@pytest.mark.parametrize("method", METHODS, ids=lambda method: method.name)
def test_layout_is_a_normalised_float64_array(method):
    features = random_features()
    layout = sm.compute_layout(features, sm.LayoutOptions(method=method))
    assert layout.shape == (8, 2) and layout.dtype == np.float64
    np.testing.assert_allclose(layout.mean(axis=0), 0.0, atol=1e-12)
    assert np.mean(np.sum(layout**2, axis=1)) == pytest.approx(1.0, abs=1e-12)
    assert layout[0, 0] <= 0.0
    off_axis = np.flatnonzero(np.abs(layout[:, 1]) > 1e-9)
    assert layout[off_axis[0], 1] > 0.0


def test_layout_accepts_lists_and_float32_and_repeats_exactly():
    features = random_features(6, 10, seed=1)
    layout = sm.compute_layout(features)
    np.testing.assert_array_equal(sm.compute_layout(features.tolist()), layout)
    np.testing.assert_allclose(sm.compute_layout(features.astype(np.float32)), layout, atol=1e-5)


def test_options_keywords_fields_and_repr():
    defaults = sm.LayoutOptions()
    assert (defaults.method, defaults.neighbours, defaults.regularization) == (sm.LayoutMethod.LLE, 0, 1e-3)
    options = sm.LayoutOptions(method=sm.LayoutMethod.LTSA, neighbours=4, regularization=0.01)
    assert repr(options) == "LayoutOptions(method=LayoutMethod.LTSA, neighbours=4, regularization=0.01)"
    options.neighbours = 5
    options.method = sm.LayoutMethod.Isomap
    assert (options.method, options.neighbours) == (sm.LayoutMethod.Isomap, 5)
    with pytest.raises(TypeError):
        sm.LayoutOptions(sm.LayoutMethod.LLE)  # keywords only


def test_explicit_default_neighbour_count_gives_the_same_layout():
    features = random_features(9, 20, seed=2)
    by_default = sm.compute_layout(features)
    np.testing.assert_array_equal(sm.compute_layout(features, sm.LayoutOptions(neighbours=5)), by_default)


def test_three_keyframes_keep_their_distances():
    features = random_features(3, 12, seed=3)
    layout = sm.compute_layout(features)
    pairs = [(0, 1), (1, 2), (0, 2)]
    in_plane = np.array([np.linalg.norm(layout[i] - layout[j]) for i, j in pairs])
    in_shape_space = np.array([np.linalg.norm(features[i] - features[j]) for i, j in pairs])
    np.testing.assert_allclose(in_plane / in_shape_space, in_plane[0] / in_shape_space[0], rtol=1e-12)


def test_layout_errors_raise_value_error_with_the_message():
    features = random_features(6, 10, seed=4)
    with raises_value_error("a layout needs at least 3 keyframes (rows of features), got 2"):
        sm.compute_layout(features[:2])
    with raises_value_error("features must have shape (n, d), got (6,)"):
        sm.compute_layout(features[:, 0])
    duplicate = features.copy()
    duplicate[5] = duplicate[2]
    with raises_value_error("keyframes 2 and 5 have the same feature vector"):
        sm.compute_layout(duplicate)
    nan = features.copy()
    nan[3, 1] = np.nan
    with raises_value_error("features row 3 holds a NaN or infinite value"):
        sm.compute_layout(nan)
    line = features[0] + np.outer([0.0, 1.0, 0.5], features[1])
    with raises_value_error("keyframes lie on a line in shape space"):
        sm.compute_layout(line)
    with raises_value_error("LayoutOptions.neighbours must be >= 0"):
        sm.compute_layout(features, sm.LayoutOptions(neighbours=-2))


def test_delaunay_triangles_are_int32_counter_clockwise_and_empty_circled():
    points = np.random.default_rng(5).uniform(-1.0, 1.0, size=(30, 2))
    triangles = sm.delaunay_triangulation(points)
    assert triangles.dtype == np.int32 and triangles.ndim == 2 and triangles.shape[1] == 3
    a, b, c = (points[triangles[:, corner]] for corner in range(3))
    assert np.all(np.cross(b - a, c - a) > 0.0)
    for triangle, pa, pb, pc in zip(triangles, a, b, c):
        others = np.setdiff1d(np.arange(len(points)), triangle)
        rows = np.stack([np.concatenate([p - points[others], np.sum((p - points[others]) ** 2, axis=1,
                                                                      keepdims=True)], axis=1)
                         for p in (pa, pb, pc)], axis=1)
        assert np.all(np.linalg.det(rows) <= 1e-12)


def test_delaunay_errors_raise_value_error_with_the_message():
    with raises_value_error("points must have shape (n, 2), got (4, 3)"):
        sm.delaunay_triangulation(np.zeros((4, 3)))
    with raises_value_error("a triangulation needs at least 3 points, got 2"):
        sm.delaunay_triangulation([[0.0, 0.0], [1.0, 0.0]])
    with raises_value_error("points 0 and 2 coincide"):
        sm.delaunay_triangulation([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    with raises_value_error("collinear"):
        sm.delaunay_triangulation([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    with raises_value_error("points row 1 holds a NaN or infinite value"):
        sm.delaunay_triangulation([[0.0, 0.0], [np.inf, 0.0], [0.0, 1.0]])


def reference_lle(features, k, regularization=1e-3):
    """Eqs (1)-(2) in numpy, normalised as compute_layout documents for a whitened embedding."""
    n = len(features)
    distances = np.linalg.norm(features[:, None] - features[None], axis=2)
    weights = np.zeros((n, n))
    for i in range(n):
        neighbours = sorted((j for j in range(n) if j != i), key=lambda j: (distances[i, j], j))[:k]
        differences = features[neighbours] - features[i]
        gram = differences @ differences.T
        gram += (regularization * np.trace(gram) + 1e-100) * np.eye(k)
        w = np.linalg.solve(gram, np.ones(k))
        weights[i, neighbours] = w / w.sum()
    residual = np.eye(n) - weights
    _, vectors = np.linalg.eigh(residual.T @ residual)
    layout = vectors[:, 1:3] - vectors[:, 1:3].mean(axis=0)  # the constant eigenvector dropped
    layout /= np.sqrt(np.mean(np.sum(layout**2, axis=1)))
    angle = np.pi - np.arctan2(layout[0, 1], layout[0, 0])  # no principal axis: keyframe 0 to -x
    rotation = np.array([[np.cos(angle), np.sin(angle)], [-np.sin(angle), np.cos(angle)]])
    layout = layout @ rotation
    if layout[np.flatnonzero(np.abs(layout[:, 1]) > 1e-9)[0], 1] < 0.0:
        layout[:, 1] *= -1.0
    return layout


def test_small_lle_matches_a_numpy_reference():
    features = random_features(7, 5, seed=6)
    np.testing.assert_allclose(sm.compute_layout(features), reference_lle(features, k=4), atol=1e-9)


def doubled_areas(points, triangles):
    a, b, c = (points[triangles[:, k]] for k in range(3))
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


@pytest.mark.parametrize("squeeze", [1.0, 0.1], ids=["spread", "squeezed"])
def test_relaxed_layout_keeps_its_triangles_valid_and_the_domain_unfolded(squeeze):
    rng = np.random.default_rng(3)
    for n in range(4, 16):
        points = rng.normal(size=(n, 2)) * [1.0, squeeze]
        triangles = sm.delaunay_triangulation(points)
        relaxed = sm.relax_layout(points, triangles)
        assert relaxed.shape == (n, 2) and relaxed.dtype == np.float64
        assert (doubled_areas(relaxed, triangles) > 0).all()
        # The relaxed drawing keeps the input's place and size: centroid and RMS radius of the fit.
        np.testing.assert_allclose(relaxed.mean(axis=0), points.mean(axis=0), atol=1e-12)
        domain = sm.ShapeDomain(sm.LoopSurface(n, triangles), relaxed, 16)
        assert domain.folded_triangle_count == 0, f"n = {n}"


def test_relax_layout_errors_raise_value_error_with_the_message():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [3.0, 0.0], [4.0, 0.0], [3.0, 1.0]])
    with raises_value_error("do not form a disk"):
        sm.relax_layout(points, [[0, 1, 2], [3, 4, 5]])
    with raises_value_error("point 3 lies on no triangle"):
        sm.relax_layout(points[:4], [[0, 1, 2]])
    with raises_value_error("triangles must have shape (#T, 3)"):
        sm.relax_layout(points, [[0, 1]])
    with raises_value_error("NaN or infinite"):
        sm.relax_layout([[0.0, 0.0], [np.nan, 0.0], [0.0, 1.0]], [[0, 1, 2]])
