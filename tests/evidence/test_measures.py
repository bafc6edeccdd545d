"""measures.py: the quality measures of the evidence run, checked on families with known answers."""

import numpy as np
import pytest

import procedural_meshes
from evidence import measures


def edges_of(mesh):
    return mesh.topology().edges


def rigid_sequence(positions, count, seed):
    """(count, #V, 3): positions moved by count different proper rigid motions."""
    rng = np.random.default_rng(seed)
    return np.stack([positions @ procedural_meshes.random_rotation(seed + k).T + rng.normal(size=3)
                     for k in range(count)])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rigid_motions_keep_every_length(procedural_mesh, seed):
    frames = rigid_sequence(procedural_mesh.positions, 7, seed)
    key_frames = np.array([0, 3, 6])
    worst, mean = measures.length_deviation(frames, frames[key_frames], key_frames, edges_of(procedural_mesh))
    assert worst.shape == mean.shape == (7,)
    assert worst.max() <= 1e-12


@pytest.mark.parametrize("scale", [0.5, 1.1, 3.0])
def test_uniform_scaling_between_equal_keyframes_deviates_by_the_scale(icosphere, scale):
    keys = np.stack([icosphere.positions, icosphere.positions])
    frames = np.stack([icosphere.positions, scale * icosphere.positions, icosphere.positions])
    worst, mean = measures.length_deviation(frames, keys, np.array([0, 2]), edges_of(icosphere))
    np.testing.assert_allclose(worst, [0.0, abs(scale - 1.0), 0.0], atol=1e-12)
    np.testing.assert_allclose(mean, worst, atol=1e-12)


def test_interpolation_between_keys_is_piecewise_linear():
    values = np.array([[0.0, 1.0], [4.0, 1.0], [4.0, -5.0]])
    interpolated = measures.interpolate_between_keys(values, np.array([0, 4, 6]))
    np.testing.assert_allclose(interpolated[:, 0], [0, 1, 2, 3, 4, 4, 4])
    np.testing.assert_allclose(interpolated[:, 1], [1, 1, 1, 1, 1, -2, -5])


@pytest.mark.parametrize("seed", [0, 5])
def test_trajectories_linear_in_time_have_no_second_difference(cloth, seed):
    velocity = np.random.default_rng(seed).normal(size=cloth.positions.shape)
    frames = np.stack([cloth.positions + t * velocity for t in range(9)])
    mean, worst = measures.smoothness(frames, 2.0)
    assert np.isnan(mean[0]) and np.isnan(worst[-1])
    assert np.nanmax(worst) <= 1e-12
    assert measures.keyframe_jumps(frames, np.array([0, 4, 8]), 2.0).max() <= 1e-12


def test_a_kink_jumps_by_the_change_of_velocity(cloth):
    rng = np.random.default_rng(3)
    before, after = rng.normal(size=cloth.positions.shape), rng.normal(size=cloth.positions.shape)
    kink, diagonal = 5, 3.0
    frames = np.stack([cloth.positions + (t if t <= kink else kink) * before + max(t - kink, 0) * after
                       for t in range(11)])
    jumps = measures.keyframe_jumps(frames, np.array([0, kink, 10]), diagonal)
    expected = np.linalg.norm(after - before, axis=1).max() / diagonal
    np.testing.assert_allclose(jumps, [expected], rtol=1e-12)
    _, worst = measures.smoothness(frames, diagonal)
    assert np.nanargmax(worst) == kink
    assert np.delete(worst[1:-1], kink - 1).max() <= 1e-12


def test_keyframe_error_is_the_largest_vertex_offset(icosphere):
    frames = rigid_sequence(icosphere.positions, 5, 4)
    key_frames = np.array([0, 2, 4])
    keys = frames[key_frames].copy()
    assert measures.keyframe_error(frames, keys, key_frames, 1.0).max() == 0.0
    keys[1, 7] += [0.0, 0.3, 0.4]
    np.testing.assert_allclose(measures.keyframe_error(frames, keys, key_frames, 2.0), [0.0, 0.25, 0.0], atol=1e-15)


@pytest.mark.parametrize("size", [(1.0, 1.0, 1.0), (2.0, 0.5, 3.0)])
@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (5.0, -2.0, 1.0)])
def test_volume_of_a_box_is_the_product_of_its_sides(size, offset):
    cube = procedural_meshes.cube()
    triangles = cube.topology().triangles
    positions = cube.positions * size + offset
    assert measures.is_closed(triangles)
    assert abs(measures.signed_volume(positions, triangles)) == pytest.approx(np.prod(size), rel=1e-12)


@pytest.mark.parametrize("subdivisions, tolerance", [(3, 0.02), (4, 0.005)])
def test_volume_of_a_sphere_approximation_tends_to_the_ball(subdivisions, tolerance):
    sphere = procedural_meshes.icosphere(subdivisions, radius=2.0, bump=0.0)
    volume = abs(measures.signed_volume(sphere.positions + [1.0, 2.0, 3.0], sphere.topology().triangles))
    ball = 4.0 / 3.0 * np.pi * 2.0**3
    assert volume < ball                        # inscribed polyhedron
    assert volume == pytest.approx(ball, rel=tolerance)


def test_volume_change_against_linearly_blended_volumes():
    cube = procedural_meshes.cube()
    triangles = cube.topology().triangles
    keys = np.stack([cube.positions, 2.0 * cube.positions])
    frames = np.stack([cube.positions, 1.5 * cube.positions, 2.0 * cube.positions])
    change = measures.volume_change(frames, keys, np.array([0, 2]), triangles)
    np.testing.assert_allclose(change, [0.0, abs(1.5**3 - 4.5) / 4.5, 0.0], atol=1e-12)


def test_open_and_non_manifold_meshes_are_not_closed(cloth, non_manifold_fin, two_pieces):
    assert not measures.is_closed(cloth.topology().triangles)
    assert not measures.is_closed(non_manifold_fin.topology().triangles)
    assert not measures.is_closed(two_pieces.topology().triangles)   # the sphere is closed, the sheet is not
    with pytest.raises(ValueError, match="closed"):
        measures.signed_volume(cloth.positions, cloth.topology().triangles)


def test_ground_truth_distance_of_a_shifted_sequence(icosphere):
    truth = rigid_sequence(icosphere.positions, 4, 9)
    worst, mean, rms = measures.ground_truth_distance(truth + [0.0, 0.6, 0.8], truth, 4.0)
    np.testing.assert_allclose(worst, 0.25)
    np.testing.assert_allclose(mean, 0.25)
    np.testing.assert_allclose(rms, 0.25)


def test_rms_distance_to_truth_weighs_the_far_vertices_more():
    truth = np.zeros((2, 2, 3))
    frames = truth.copy()
    frames[0, 0, 0], frames[1, 1, 1] = 3.0, 4.0             # frame 0: distances 3, 0; frame 1: 0, 4
    worst, mean, rms = measures.ground_truth_distance(frames, truth, 2.0)
    np.testing.assert_allclose(worst, [1.5, 2.0])
    np.testing.assert_allclose(mean, [0.75, 1.0])
    np.testing.assert_allclose(rms, [np.sqrt(4.5) / 2, np.sqrt(8.0) / 2])
    np.testing.assert_allclose(np.sqrt(np.mean(rms**2)), np.sqrt((9 + 16) / 4) / 2)   # the sequence's RMS


def trajectory(xs):
    """(F, 1, 3): one vertex moving along x through the positions xs."""
    return np.array([[[x, 0.0, 0.0]] for x in xs], dtype=np.float64)


def segment(lengths):
    """(F, 2, 3): an edge from the origin along x of each length."""
    return np.array([[[0.0, 0.0, 0.0], [length, 0.0, 0.0]] for length in lengths], dtype=np.float64)


def test_cycle_padding_continues_round_the_cycle():
    values = np.arange(4)
    np.testing.assert_array_equal(measures.cycle_padded(values), [0, 1, 2, 3, 0])
    np.testing.assert_array_equal(measures.cycle_padded(values, before=1, after=1), [3, 0, 1, 2, 3, 0])
    with pytest.raises(ValueError, match="before"):
        measures.cycle_padded(values, before=5)


def test_closed_interpolation_runs_from_the_last_key_back_to_the_first():
    interpolated = measures.interpolate_between_keys([0.0, 4.0, 2.0], [0, 2, 4], period=6)
    np.testing.assert_allclose(interpolated, [0, 2, 4, 3, 2, 1])


def test_closed_second_differences_wrap_round_the_seam():
    frames = trajectory([0.0, 1.0, 3.0, 6.0])             # followed by frame 0 again
    differences = measures.second_differences(frames, 1.0, closed=True)
    np.testing.assert_allclose(differences[:, 0], [7.0, 1.0, 1.0, 9.0])   # 1 - 0 + 6, 3 - 2 + 0, 6 - 6 + 1, 0 - 12 + 3
    mean, worst = measures.smoothness(frames, 2.0, closed=True)
    np.testing.assert_allclose(worst, [3.5, 0.5, 0.5, 4.5])                # no frame without neighbours
    np.testing.assert_allclose(mean, worst)


def test_every_key_of_a_cycle_has_a_jump():
    frames = trajectory([0.0, 1.0, 3.0, 6.0])
    np.testing.assert_allclose(measures.keyframe_jumps(frames, [0, 2], 1.0, closed=True), [7.0, 1.0])
    assert measures.keyframe_jumps(frames, [0, 1, 3], 1.0).shape == (1,)   # open: interior keys only


def test_closed_length_deviation_measures_the_seam_against_last_and_first_key():
    keys = segment([1.0, 3.0])                            # key frames 0 and 2 of 4: 1 -> 3 -> 1
    frames = segment([1.0, 2.0, 3.0, 3.0])                # the linear lengths are 1, 2, 3, 2
    worst, mean = measures.length_deviation(frames, keys, [0, 2], np.array([[0, 1]]), closed=True)
    np.testing.assert_allclose(worst, [0.0, 0.0, 0.0, 0.5])
    np.testing.assert_allclose(mean, worst)


def test_closed_volume_change_measures_the_seam_against_last_and_first_key():
    cube = procedural_meshes.cube()
    triangles = cube.topology().triangles
    keys = np.stack([cube.positions, 2.0 * cube.positions])          # volumes 1 and 8
    frames = np.stack([cube.positions, 2.0 * cube.positions, 2.0 * cube.positions])
    change = measures.volume_change(frames, keys, [0, 1], triangles, closed=True)
    np.testing.assert_allclose(change, [0.0, 0.0, abs(8.0 - 4.5) / 4.5], atol=1e-12)   # frame 2: halfway 8 -> 1


def test_closed_keyframe_error_has_one_entry_per_key():
    frames = trajectory([0.0, 1.0, 3.0, 6.0])
    error = measures.keyframe_error(frames, trajectory([0.0, 2.0]), [0, 2], 0.5, closed=True)
    np.testing.assert_allclose(error, [0.0, 2.0])


@pytest.mark.parametrize("call, message", [
    (lambda f, k, e: measures.length_deviation(f[:, :, :2], k, [0, 2], e), "frames must have shape"),
    (lambda f, k, e: measures.length_deviation(f, k, [1, 2], e), "key_frames must increase"),
    (lambda f, k, e: measures.length_deviation(f, k, [0, 0], e), "key_frames must increase"),
    (lambda f, k, e: measures.length_deviation(f, k[:1], [0, 2], e), "one \\(#V, 3\\) pose per key frame"),
    (lambda f, k, e: measures.length_deviation(f, k, [0, 2], e + 10_000), "outside"),
    (lambda f, k, e: measures.length_deviation(f, k, [0, 2], e.astype(float)), "integer"),
    (lambda f, k, e: measures.smoothness(f, 0.0), "positive length"),
    (lambda f, k, e: measures.smoothness(f[:2], 1.0), "at least 3 frames"),
    (lambda f, k, e: measures.keyframe_error(np.where(np.ones_like(f, bool), np.nan, f), k, [0, 2], 1.0), "NaN"),
    (lambda f, k, e: measures.ground_truth_distance(f, f[:2], 1.0), "shape of frames"),
    (lambda f, k, e: measures.interpolate_between_keys(k, [0, 1, 2]), "2 key values for 3 key frames"),
    (lambda f, k, e: measures.interpolate_between_keys(k, [0, 3], period=3), "below 3"),
    (lambda f, k, e: measures.length_deviation(f, k, [0, 3], e, closed=True), "key_frames must increase"),
    (lambda f, k, e: measures.keyframe_jumps(f, [1, 2], 1.0, closed=True), "key_frames must increase"),
])
def test_bad_input_names_the_problem(icosphere, call, message):
    frames = rigid_sequence(icosphere.positions, 3, 1)
    with pytest.raises(ValueError, match=message):
        call(frames, frames[[0, 2]], edges_of(icosphere))


def test_an_edge_of_zero_length_is_refused(cloth):
    keys = np.stack([cloth.positions, cloth.positions])
    edges = edges_of(cloth)
    keys[0, edges[0, 1]] = keys[0, edges[0, 0]]
    with pytest.raises(ValueError, match="zero length"):
        measures.length_deviation(keys, keys, [0, 1], edges)
