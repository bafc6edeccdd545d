"""evidence/blender_baselines.py returns Blender's own frames: the keys at their frames, the
vertex average halfway along a linear relative-key blend, the Bezier one easing between its two keys,
and the spline settings in effect; on a
closed path the loop: the seam's step blends the last key into the first, and the splines are the
uniform cyclic ones."""

import importlib.util

import numpy as np
import pytest

from conftest import BLENDER, REPOSITORY


def load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# Loaded by path: the baseline script needs only numpy, not the compiled package.
baselines = load("blender_baselines", REPOSITORY / "evidence" / "blender_baselines.py")
make_examples = load("make_examples", REPOSITORY / "blend_examples" / "make_examples.py")
M = 4


def twisted_bar_in_blender(path, closed):
    """(keys (4, #V, 3), path, Blender's result) of the twisted bar's four keys along path."""
    if BLENDER is None:
        pytest.skip("blender is not installed")
    positions, polygons, poses = make_examples.twisted_bar()
    keys = np.stack([positions] + list(poses.values()))
    corners = np.array([v for polygon in polygons for v in polygon])
    sizes = np.array([len(polygon) for polygon in polygons])
    return keys, path, baselines.evaluate_in_blender(keys, corners, sizes, path, M, closed=closed)


@pytest.fixture(scope="module")
def evaluated():
    return twisted_bar_in_blender(np.array([1, 0, 2, 0, 3]), closed=False)   # starts off the first key, revisits it


@pytest.fixture(scope="module")
def evaluated_closed():
    return twisted_bar_in_blender(np.array([2, 0, 3, 1]), closed=True)


def cyclic_spline(keys, path, weights):
    """(P M, #V, 3) the uniform cubic spline with the given (M, 4) weights of the four keys around each
    step, on the cycle path[0] .. path[-1], path[0]: step i blends path[i - 1], .. path[i + 2] (wrapped)."""
    frames = []
    for step in range(len(path)):
        around = keys[path[np.arange(step - 1, step + 3) % len(path)]]
        frames.extend(np.tensordot(weights, around, axes=1))
    return np.array(frames)


def catmull_rom_weights(t):
    """(len(t), 4) uniform Catmull-Rom weights of p0 .. p3 on the segment p1 -> p2."""
    return 0.5 * np.column_stack([-t + 2 * t**2 - t**3, 2 - 5 * t**2 + 3 * t**3, t + 4 * t**2 - 3 * t**3, -t**2 + t**3])


def bspline_weights(t):
    """(len(t), 4) uniform cubic B-spline weights of p0 .. p3 on the segment between p1 and p2."""
    return np.column_stack([(1 - t)**3, 3 * t**3 - 6 * t**2 + 4, -3 * t**3 + 3 * t**2 + 3 * t + 1, t**3]) / 6.0


def test_every_method_has_every_frame(evaluated):
    keys, path, result = evaluated
    assert result["blender_version"].startswith("3.")
    for method in baselines.METHODS:
        assert result[method]["frames"].shape == (baselines.frame_count(len(path), M),) + keys.shape[1:]
        assert result[method]["seconds"].shape == (baselines.frame_count(len(path), M),)
        assert np.isfinite(result[method]["frames"]).all()


@pytest.mark.parametrize("run", ["evaluated", "evaluated_closed"])
@pytest.mark.parametrize("method", ["blender_linear", "blender_bezier", "blender_catmull_rom"])
def test_key_frames_show_the_keys(request, run, method):
    keys, path, result = request.getfixturevalue(run)
    float32 = 1e-6 * np.abs(keys).max()
    for step, key in enumerate(path):
        np.testing.assert_allclose(result[method]["frames"][step * M], keys[key], atol=float32)


def test_linear_relative_keys_halfway_are_the_vertex_average(evaluated):
    keys, path, result = evaluated
    float32 = 1e-6 * np.abs(keys).max()
    for step in range(len(path) - 1):
        average = 0.5 * (keys[path[step]] + keys[path[step + 1]])
        np.testing.assert_allclose(result["blender_linear"]["frames"][step * M + M // 2], average, atol=float32)


def test_bezier_relative_keys_blend_two_keys_easing_out_of_one_and_into_the_next(evaluated):
    keys, path, result = evaluated
    float32 = 1e-6 * np.abs(keys).max()
    for step in range(len(path) - 1):
        before, after = keys[path[step]], keys[path[step + 1]]
        frames = result["blender_bezier"]["frames"][step * M:(step + 1) * M + 1]
        change = (after - before).ravel()
        weights = [float(np.dot((frame - before).ravel(), change) / np.dot(change, change)) for frame in frames]
        for frame, weight in zip(frames, weights):
            np.testing.assert_allclose(frame, before + weight * (after - before), atol=float32)   # the two keys only
        assert weights[0] == pytest.approx(0, abs=1e-6) and weights[-1] == pytest.approx(1, abs=1e-6)
        assert weights[M // 2] == pytest.approx(0.5, abs=1e-6)
        assert weights[1] < 0.8 / M and weights[-2] > 1 - 0.8 / M, weights   # eased: slower than linear at the keys


def test_the_spline_interpolations_are_in_effect(evaluated):
    keys, path, result = evaluated
    halfway = M // 2 + M
    linear = result["blender_linear"]["frames"][halfway]
    assert np.abs(result["blender_catmull_rom"]["frames"][halfway] - linear).max() > 1e-3
    # Blender's B-spline approximates: it misses the interior keys.
    assert np.abs(result["blender_bspline"]["frames"][2 * M] - keys[path[2]]).max() > 1e-3


def test_a_closed_path_has_one_frame_per_step_and_key(evaluated_closed):
    keys, path, result = evaluated_closed
    for method in baselines.METHODS:
        assert result[method]["frames"].shape == (len(path) * M,) + keys.shape[1:]


def test_the_seam_of_linear_keys_blends_the_last_key_into_the_first(evaluated_closed):
    keys, path, result = evaluated_closed
    float32 = 1e-6 * np.abs(keys).max()
    np.testing.assert_allclose(result["blender_linear"]["frames"][-M // 2], 0.5 * (keys[path[-1]] + keys[path[0]]),
                               atol=float32)


@pytest.mark.parametrize("method, weights", [("blender_catmull_rom", catmull_rom_weights),
                                             ("blender_bspline", bspline_weights)])
def test_closed_splines_are_the_uniform_cyclic_ones(evaluated_closed, method, weights):
    keys, path, result = evaluated_closed
    expected = cyclic_spline(keys, path, weights(np.arange(M) / M))
    np.testing.assert_allclose(result[method]["frames"], expected, atol=1e-6 * np.abs(keys).max())   # float32
