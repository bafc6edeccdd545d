"""shape_manifold/blender_baselines.py returns Blender's own frames: the keys at their frames, the
vertex average halfway along a linear relative-key blend, and the spline settings in effect."""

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
baselines = load("blender_baselines", REPOSITORY / "python" / "shape_manifold" / "blender_baselines.py")
make_examples = load("make_examples", REPOSITORY / "blend_examples" / "make_examples.py")
M = 4


@pytest.fixture(scope="module")
def evaluated():
    if BLENDER is None:
        pytest.skip("blender is not installed")
    positions, polygons, poses = make_examples.twisted_bar()
    keys = np.stack([positions] + list(poses.values()))
    corners = np.array([v for polygon in polygons for v in polygon])
    sizes = np.array([len(polygon) for polygon in polygons])
    path = np.array([1, 0, 2, 0, 3])          # starts off the first key and revisits it
    return keys, path, baselines.evaluate_in_blender(keys, corners, sizes, path, M)


def test_every_method_has_every_frame(evaluated):
    keys, path, result = evaluated
    assert result["blender_version"].startswith("3.")
    for method in baselines.METHODS:
        assert result[method]["frames"].shape == (baselines.frame_count(len(path), M),) + keys.shape[1:]
        assert result[method]["seconds"].shape == (baselines.frame_count(len(path), M),)
        assert np.isfinite(result[method]["frames"]).all()


@pytest.mark.parametrize("method", ["blender_linear", "blender_catmull_rom"])
def test_key_frames_show_the_keys(evaluated, method):
    keys, path, result = evaluated
    float32 = 1e-6 * np.abs(keys).max()
    for step, key in enumerate(path):
        np.testing.assert_allclose(result[method]["frames"][step * M], keys[key], atol=float32)


def test_linear_relative_keys_halfway_are_the_vertex_average(evaluated):
    keys, path, result = evaluated
    float32 = 1e-6 * np.abs(keys).max()
    for step in range(len(path) - 1):
        average = 0.5 * (keys[path[step]] + keys[path[step + 1]])
        np.testing.assert_allclose(result["blender_linear"]["frames"][step * M + M // 2], average, atol=float32)


def test_the_spline_interpolations_are_in_effect(evaluated):
    keys, path, result = evaluated
    halfway = M // 2 + M
    linear = result["blender_linear"]["frames"][halfway]
    assert np.abs(result["blender_catmull_rom"]["frames"][halfway] - linear).max() > 1e-3
    # Blender's B-spline approximates: it misses the interior keys.
    assert np.abs(result["blender_bspline"]["frames"][2 * M] - keys[path[2]]).max() > 1e-3
