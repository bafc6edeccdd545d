"""interpolation_bound.py: the weight schemes it compares interpolate the keys and blend affinely."""

import numpy as np
import pytest

import shape_manifold as sm
from evidence import interpolation_bound


@pytest.mark.parametrize("scheme", interpolation_bound.SCHEMES)
@pytest.mark.parametrize("keys, frames_per_step", [(4, 3), (6, 4), (9, 5)])
def test_every_scheme_passes_through_the_keys_with_weights_summing_to_one(scheme, keys, frames_per_step):
    weights = interpolation_bound.scheme_weights(scheme, keys, frames_per_step)
    assert weights.shape == (keys * frames_per_step, keys)
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(weights[::frames_per_step], np.eye(keys), atol=1e-12)


@pytest.mark.parametrize("keys, frames_per_step", [(4, 3), (6, 4), (7, 8)])
def test_the_sequence_scheme_is_keyframe_sequence_of_the_keys_in_a_loop(keys, frames_per_step):
    sequence = sm.KeyframeSequence(keys, list(range(keys)), True)
    expected = sequence.weights_along(sequence.parameters_per_segment(frames_per_step))
    np.testing.assert_allclose(interpolation_bound.scheme_weights("sequence", keys, frames_per_step), expected, atol=1e-12)


@pytest.mark.parametrize("scheme", ["quintic_5point", "lagrange_6point", "periodic_spline"])
def test_higher_order_schemes_follow_a_smooth_cycle_closer_than_catmull_rom(scheme):
    # Keys on one period of a sine: the schemes that use more keys per step follow it more closely.
    keys, frames_per_step = 8, 6
    truth = np.sin(2 * np.pi * np.arange(keys * frames_per_step) / (keys * frames_per_step))
    values = truth[::frames_per_step]

    def error(name):
        return np.abs(interpolation_bound.scheme_weights(name, keys, frames_per_step) @ values - truth).max()

    assert error(scheme) < 0.5 * error("catmull_rom")


def test_an_unknown_scheme_is_refused():
    with pytest.raises(ValueError, match="unknown local scheme"):
        interpolation_bound.local_weights("bezier", 0.5)


@pytest.mark.parametrize("scheme, offsets", [("catmull_rom", (-1, 0, 1, 2)), ("sequence", (-1, 0, 1, 2)),
                                             ("quintic_5point", (-2, -1, 0, 1, 2, 3))])
@pytest.mark.parametrize("keys, frames_per_step", [(6, 4), (7, 3)])
def test_the_fitted_scheme_recovers_a_fixed_scheme_that_made_the_truth(scheme, offsets, keys, frames_per_step):
    # Frames made by a time-symmetric fixed scheme from random keys: the fit finds that scheme again.
    random = np.random.default_rng(keys * frames_per_step)
    positions = random.normal(size=(keys, 40, 3))
    expected = interpolation_bound.scheme_weights(scheme, keys, frames_per_step)
    truth = np.einsum("fk,kvx->fvx", expected, positions)
    fitted = interpolation_bound.fitted_scheme_weights(positions, truth, offsets)
    np.testing.assert_allclose(fitted, expected, atol=1e-9)


def test_the_fitted_scheme_interpolates_and_is_affine_on_any_truth():
    random = np.random.default_rng(3)
    keys, frames_per_step = 6, 4
    fitted = interpolation_bound.fitted_scheme_weights(random.normal(size=(keys, 30, 3)),
                                                       random.normal(size=(keys * frames_per_step, 30, 3)), (-1, 0, 1, 2))
    np.testing.assert_allclose(fitted.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(fitted[::frames_per_step], np.eye(keys), atol=1e-12)


@pytest.mark.parametrize("frames, offsets", [(23, (-1, 0, 1, 2)), (24, (-1, 0, 1)), (24, (0, 1, 2, 3))])
def test_the_fitted_scheme_refuses_uneven_steps_and_asymmetric_offsets(frames, offsets):
    with pytest.raises(ValueError, match="do not split|not symmetric"):
        interpolation_bound.fitted_scheme_weights(np.zeros((6, 5, 3)), np.zeros((frames, 5, 3)), offsets)


@pytest.mark.parametrize("keys, frames_per_step", [(6, 4), (5, 3), (4, 6)])
def test_symmetric_scheme_parameters_round_trip(keys, frames_per_step):
    for scheme in ("catmull_rom", "sequence"):
        weights = interpolation_bound.scheme_weights(scheme, keys, frames_per_step)
        parameters = interpolation_bound.symmetric_scheme_parameters(weights, frames_per_step)
        np.testing.assert_allclose(interpolation_bound.symmetric_scheme_weights(parameters, keys, frames_per_step),
                                   weights, atol=1e-12)


def test_the_search_reaches_the_least_squares_fit_of_the_same_cost():
    # Two routes to the best 4-key scheme in vertex space: the closed-form fit, and the search on its cost.
    random = np.random.default_rng(5)
    keys, frames_per_step = 6, 4
    positions = random.normal(size=(keys, 20, 3))
    truth = random.normal(size=(keys * frames_per_step, 20, 3))

    def cost(weights):
        return float(np.sum((np.einsum("fk,kvx->fvx", weights, positions) - truth) ** 2))

    fitted = interpolation_bound.fitted_scheme_weights(positions, truth, (-1, 0, 1, 2))
    start = interpolation_bound.scheme_weights("sequence", keys, frames_per_step)
    searched = interpolation_bound.searched_scheme_weights(cost, start, keys, frames_per_step, 2000)
    assert cost(searched) == pytest.approx(cost(fitted), rel=1e-6)
    assert cost(searched) < cost(start)
