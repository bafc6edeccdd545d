"""LoopSurface and ShapeDomain from Python: shapes and dtypes, ValueError messages on bad input, and the
properties the C++ tests check (partition of unity, keyframe round trips) seen through the bindings."""

import numpy as np
import pytest

import shape_manifold as sm

# Delaunay triangulation of 10 scattered points (as tests/native/loop_surface_test.cpp, scattered_ten):
# interior vertices 1 (valence 4), 8 and 9 (valence 6), the others on the boundary.
POINTS = np.array([[0.0, 0.0], [1.0, 0.25], [1.9, -0.2], [2.6, 0.6], [2.3, 1.7], [1.4, 2.3], [0.3, 2.0],
                   [-0.5, 1.1], [0.9, 1.0], [1.7, 0.9]])
TRIANGLES = np.array([[0, 2, 1], [0, 1, 8], [0, 8, 7], [1, 2, 9], [1, 9, 8], [2, 3, 9], [3, 4, 9], [4, 5, 9],
                      [5, 6, 8], [5, 8, 9], [6, 7, 8]])
N = len(POINTS)


@pytest.fixture(scope="module")
def surface():
    return sm.LoopSurface(N, TRIANGLES)


@pytest.fixture(scope="module")
def domain(surface):
    return sm.ShapeDomain(surface, POINTS, tessellation_rate=8)


def test_options_defaults_and_keywords():
    options = sm.LoopSurfaceOptions()
    assert options.interpolation == sm.InterpolationMode.Exact
    assert options.progressive_steps == 5
    progressive = sm.LoopSurfaceOptions(interpolation=sm.InterpolationMode.Progressive, progressive_steps=3)
    assert progressive.progressive_steps == 3
    assert "Progressive" in repr(progressive)


def test_surface_shapes(surface):
    assert (surface.vertex_count, surface.face_count) == (N, len(TRIANGLES))
    assert surface.triangles.shape == (len(TRIANGLES), 3) and surface.triangles.dtype == np.int32
    assert not surface.triangles.flags.writeable
    weights, du, dv = surface.evaluate(3, 0.2, 0.3)
    for array in (weights, du, dv):
        assert array.shape == (N,) and array.dtype == np.float64
    assert surface.limit_matrix.shape == (N, N)
    assert surface.control_matrix.shape == (N, N)
    face, u, v = surface.vertex_location(8)
    assert isinstance(face, int) and isinstance(u, float) and isinstance(v, float)


def test_weights_are_a_partition_of_unity(surface):
    rng = np.random.default_rng(1)
    for _ in range(50):
        u, v = rng.uniform(0.0, 0.5, size=2)
        weights, du, dv = surface.evaluate(int(rng.integers(surface.face_count)), u, v)
        assert weights.sum() == pytest.approx(1.0, abs=1e-10)
        assert du.sum() == pytest.approx(0.0, abs=1e-9)
        assert dv.sum() == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(surface.limit_matrix.sum(axis=1), 1.0, atol=1e-12)


def test_exact_surface_passes_through_the_keyframes(surface):
    assert surface.interpolation_residual < 1e-12
    np.testing.assert_allclose(surface.limit_matrix @ surface.control_matrix, np.eye(N), atol=1e-12)
    for j in range(N):
        weights, _, _ = surface.evaluate(*surface.vertex_location(j))
        np.testing.assert_allclose(weights, np.eye(N)[j], atol=1e-9)


def test_progressive_residual_is_the_power_of_i_minus_b(surface):
    steps = 5
    progressive = sm.LoopSurface(N, TRIANGLES, sm.LoopSurfaceOptions(interpolation=sm.InterpolationMode.Progressive,
                                                                       progressive_steps=steps))
    leftover = np.linalg.matrix_power(np.eye(N) - surface.limit_matrix, steps + 1)
    assert progressive.interpolation_residual == pytest.approx(np.abs(leftover).max(), abs=1e-12)
    assert progressive.interpolation_residual > 1e-3


def test_domain_shapes(domain):
    assert domain.keyframe_points.shape == (N, 2)
    assert domain.tessellation_rate == 8
    assert domain.tessellation_triangles.shape == (len(TRIANGLES) * 64, 3)
    assert domain.tessellation_triangles.dtype == np.int32
    assert domain.tessellation_points.shape[1] == 2
    assert domain.tessellation_triangles.max() < len(domain.tessellation_points)
    assert domain.folded_triangle_count == 0
    assert 0.0 < domain.least_area_ratio <= 1.0
    outline = domain.outline()
    assert outline.shape[1] == 2 and len(outline) % 8 == 0
    assert domain.point(0, 0.1, 0.1).shape == (2,)
    assert domain.weights_at([1.0, 1.0]).shape == (N,)
    assert domain.surface.vertex_count == N


def test_keyframe_points_give_their_keyframe(domain):
    for j in range(N):
        np.testing.assert_allclose(domain.weights_at(POINTS[j]), np.eye(N)[j], atol=1e-9)


def test_locate_round_trip_and_snapping(domain, surface):
    location = domain.locate(domain.point(4, 0.3, 0.2))
    assert location.inside
    np.testing.assert_allclose(location.point, domain.point(4, 0.3, 0.2), atol=1e-9)
    np.testing.assert_allclose(domain.point(location.face, location.u, location.v), location.point, atol=1e-9)
    np.testing.assert_allclose(domain.weights_at(location.point), surface.evaluate(4, 0.3, 0.2)[0], atol=1e-8)
    face, u, v, inside, point = domain.locate(np.array([10.0, -10.0]))
    assert not inside
    assert point.shape == (2,)
    assert isinstance(domain.locate(point), sm.ShapeDomain.Location)
    assert domain.weights_at([10.0, -10.0]).sum() == pytest.approx(1.0, abs=1e-10)


def test_surface_errors(surface):
    with pytest.raises(ValueError, match=r"face 11 is outside \[0, 11\)"):
        surface.evaluate(11, 0.1, 0.1)
    with pytest.raises(ValueError, match="outside the parameter triangle"):
        surface.evaluate(0, 0.7, 0.6)
    with pytest.raises(ValueError, match="outside the parameter triangle"):
        surface.evaluate(0, -0.1, 0.2)
    with pytest.raises(ValueError, match=r"vertex 10 is outside \[0, 10\)"):
        surface.vertex_location(10)
    with pytest.raises(ValueError, match=r"triangles must have shape \(#T, 3\)"):
        sm.LoopSurface(N, TRIANGLES.ravel())
    with pytest.raises(ValueError, match="triangles must hold integers"):
        sm.LoopSurface(N, TRIANGLES.astype(float))
    with pytest.raises(ValueError, match="on no triangle"):
        sm.LoopSurface(N + 1, TRIANGLES)
    with pytest.raises(ValueError, match="progressive_steps must be >= 0"):
        sm.LoopSurface(N, TRIANGLES, sm.LoopSurfaceOptions(interpolation=sm.InterpolationMode.Progressive,
                                                           progressive_steps=-1))


def test_domain_errors(surface, domain):
    with pytest.raises(ValueError, match=r"keyframe_points must have shape \(n, 2\) = \(10, 2\), got \(9, 2\)"):
        sm.ShapeDomain(surface, POINTS[:9])
    with pytest.raises(ValueError, match="tessellation_rate must lie in"):
        sm.ShapeDomain(surface, POINTS, tessellation_rate=0)
    with pytest.raises(ValueError, match="clockwise"):
        sm.ShapeDomain(surface, POINTS * np.array([-1.0, 1.0]))
    with pytest.raises(ValueError, match=r"point must have shape \(2,\)"):
        domain.weights_at([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="finite"):
        domain.locate([np.nan, 0.0])
    with pytest.raises(ValueError, match="outside the parameter triangle"):
        domain.point(0, 0.9, 0.9)
