"""InterpolatingSpline through Python: numpy shapes in and out, interpolation, sampling, edits and the
ValueError messages of bad input."""

import re

import numpy as np
import pytest

import shape_manifold as sm


def raises_value_error(message):
    return pytest.raises(ValueError, match=re.escape(message))


@pytest.fixture
def points():
    return np.random.default_rng(4).uniform(-1.0, 1.0, size=(6, 2))


@pytest.fixture(params=[False, True], ids=["open", "closed"])
def spline(request, points):
    return sm.InterpolatingSpline(points, closed=request.param)


def test_shapes_and_counts(spline, points):
    n = len(points)
    assert spline.point_count == n
    assert spline.segment_count == (n if spline.closed else n - 1)
    assert spline.points.shape == (n, 2) and spline.points.dtype == np.float64
    assert spline.control_points.shape == (spline.segment_count + 3, 2)
    assert spline.evaluate(0.5).shape == (2,)
    assert spline.derivative(0.5, order=2).shape == (2,)
    assert spline.sample(17).shape == (17, 2)
    assert spline.sample_parameters(17).shape == (17,)
    frames = spline.sample_per_segment(4)
    assert frames.shape == (spline.segment_count * 4 + (0 if spline.closed else 1), 2)


def test_interpolates_every_point(spline, points):
    for i, point in enumerate(points):
        np.testing.assert_array_equal(spline.evaluate(i), point)
    q = spline.control_points
    np.testing.assert_allclose((q[:-2] + 4.0 * q[1:-1] + q[2:])[:len(points)] / 6.0, points, atol=1e-12)
    np.testing.assert_array_equal(spline.sample_per_segment(5)[::5][:len(points)], points)


def test_open_ends_are_natural(points):
    spline = sm.InterpolatingSpline(points)
    assert np.linalg.norm(spline.derivative(0.0, 2)) < 1e-11
    assert np.linalg.norm(spline.derivative(spline.segment_count, 2)) < 1e-11


def test_arc_length_samples_of_a_line_are_equally_spaced():
    line = sm.InterpolatingSpline(np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 4.0], [3.0, 6.0]]))
    samples = line.sample(10, sm.PathSpacing.ArcLength)
    np.testing.assert_allclose(np.linalg.norm(np.diff(samples, axis=0), axis=1), line.length / 9, rtol=1e-10)
    assert line.length == pytest.approx(np.hypot(3.0, 6.0), rel=1e-12)


def test_python_lists_and_float32_are_accepted():
    spline = sm.InterpolatingSpline([[0, 0], [1, 0], [1, 1]], closed=True)
    spline.append(np.array([0.0, 1.0], dtype=np.float32))
    spline.move_point(0, (0.1, -0.1))
    np.testing.assert_allclose(spline.points, [[0.1, -0.1], [1, 0], [1, 1], [0, 1]])


def test_edits(points):
    spline = sm.InterpolatingSpline()
    assert (spline.point_count, spline.segment_count, spline.length) == (0, 0, 0.0)
    assert spline.control_points.shape == (0, 2)
    for point in points:
        spline.append(point)
    np.testing.assert_array_equal(spline.points, points)
    on_curve = spline.evaluate(2.5)
    assert spline.insert_on_curve(2.5) == 3
    np.testing.assert_array_equal(spline.points[3], on_curve)
    assert spline.point_count == len(points) + 1
    spline.remove_last()
    np.testing.assert_array_equal(spline.points[-1], points[-2])
    spline.closed = True
    assert spline.closed and spline.segment_count == spline.point_count
    for i, point in enumerate(spline.points):
        np.testing.assert_array_equal(spline.evaluate(i), point)


def test_nearest_parameter_finds_points_on_the_curve():
    angles = np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False)
    loop = sm.InterpolatingSpline(np.column_stack([np.cos(angles), np.sin(angles)]), closed=True)
    for s in (0.3, 2.9, 6.2):
        assert loop.nearest_parameter(loop.evaluate(s)) == pytest.approx(s, abs=1e-9)


def test_arrays_are_copies(spline, points):
    spline.points[0] = 100.0
    spline.control_points[0] = 100.0
    np.testing.assert_array_equal(spline.points, points)


def test_repr(spline):
    assert repr(spline).startswith(f"InterpolatingSpline(point_count=6, closed={spline.closed}, length=")


def test_bad_input_raises_value_error(points):
    with raises_value_error("points must have shape (n, 2), got (6, 3)"):
        sm.InterpolatingSpline(np.zeros((6, 3)))
    with raises_value_error("points row 1 holds a NaN or infinite coordinate"):
        sm.InterpolatingSpline([[0.0, 0.0], [np.nan, 1.0]])
    empty = sm.InterpolatingSpline()
    for action in (lambda: empty.evaluate(0.0), lambda: empty.sample(3), lambda: empty.remove_last(),
                   lambda: empty.nearest_parameter([0.0, 0.0]), lambda: empty.sample_per_segment(2)):
        with raises_value_error("the path has no points"):
            action()
    spline = sm.InterpolatingSpline(points)
    with raises_value_error("point must have shape (2,), got (3,)"):
        spline.append([1.0, 2.0, 3.0])
    with raises_value_error("point (inf, 0) is not finite"):
        spline.append([np.inf, 0.0])
    with raises_value_error("point index 6 is outside [0, 6)"):
        spline.move_point(6, [0.0, 0.0])
    with raises_value_error("parameter 5.5 is outside [0, 5]"):
        spline.evaluate(5.5)
    with raises_value_error("parameter nan is outside [0, 5]"):
        spline.insert_on_curve(float("nan"))
    with raises_value_error("derivative order 4 is outside 1 .. 3"):
        spline.derivative(1.0, 4)
    with raises_value_error("sample count 0 must be at least 1"):
        spline.sample(0, sm.PathSpacing.ArcLength)
    with raises_value_error("frames_per_segment 0 must be at least 1"):
        spline.sample_per_segment(0)
    np.testing.assert_array_equal(spline.points, points)  # failed edits changed nothing
