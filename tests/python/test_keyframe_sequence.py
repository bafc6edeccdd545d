"""Keyframes in order (KeyframeSequence through ShapeManifold.sample_sequence): each in-between is made
from the two keys around it and their neighbours in the order, whatever the domain layout; placement
follows the same keys; the frames never leave the keys' shapes for the domain's outline; what two
consecutive keys agree on stays still between them."""

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm
from shape_manifold import sampling

SEGMENTS = 10
TWISTS = (0, 60, 150, 240, 330, 400)


@pytest.fixture(scope="module")
def bar():
    """(topology, keyframes (6, #V, 3)): a bar twisting further at every key, travelling along y."""
    triangles = pm.bar_triangles(SEGMENTS, True)
    topology = sm.MeshTopology.from_polygons((SEGMENTS + 1) * 4, triangles.ravel(), np.full(len(triangles), 3))
    keys = np.stack([pm.twisted_bar(SEGMENTS, degrees) + [0.0, 0.7 * k * k, 0.0] for k, degrees in enumerate(TWISTS)])
    return topology, keys


def sequence_frames(topology, keys, order, closed, keyframe_points=None, steps=6):
    manifold = sm.ShapeManifold(topology, keys, sm.ShapeManifoldOptions(), keyframe_points)
    sequence = sm.KeyframeSequence(len(keys), order, closed)
    path_frames = sampling.frames_of(manifold, sequence, frames_per_segment=steps)
    frames, _ = path_frames.solve(manifold)
    return manifold, path_frames.weights, frames


@pytest.mark.parametrize("closed", [False, True])
def test_frames_do_not_depend_on_the_layout(bar, closed):
    topology, keys = bar
    order = [0, 2, 1, 3, 5, 4]
    _, _, computed = sequence_frames(topology, keys, order, closed)
    for seed in range(3):
        points = np.random.default_rng(seed).normal(size=(len(keys), 2))
        _, _, shuffled = sequence_frames(topology, keys, order, closed, points)
        np.testing.assert_allclose(shuffled, computed, rtol=0, atol=1e-12)


@pytest.mark.parametrize("closed", [False, True])
def test_between_two_keys_only_they_and_their_neighbours_in_the_order_count(bar, closed):
    """Replacing a key that is not a neighbour of a segment's keys leaves that segment's frames as they were."""
    topology, keys = bar
    order, steps = [0, 1, 2, 3, 4, 5], 6
    _, weights, frames = sequence_frames(topology, keys, order, closed, steps=steps)
    changed = keys.copy()
    changed[3] = pm.twisted_bar(SEGMENTS, 10) + [0.0, 40.0, 3.0]   # far from every other key
    _, _, other = sequence_frames(topology, changed, order, closed, steps=steps)
    segment_0 = slice(0, steps + 1)   # keys 0 -> 1: neighbours 5 (closed) or none (open) and 2
    assert np.all(weights[segment_0, 3] == 0.0) and np.all(weights[segment_0, 4] == 0.0)
    np.testing.assert_allclose(other[segment_0], frames[segment_0], rtol=0, atol=1e-12)
    assert np.abs(other[2 * steps + 1] - frames[2 * steps + 1]).max() > 1e-3   # segment 2 -> 3 does change


def test_placement_follows_the_c2_curve_of_the_neighbouring_keys(bar):
    """The rigid fit onto the vertex blend maps centroid to centroid, so each frame's centroid is the
    sequence's blend of its keys' centroids: a smooth journey, never an average of far keys' places."""
    topology, keys = bar
    _, weights, frames = sequence_frames(topology, keys, list(range(len(keys))), False, steps=12)
    np.testing.assert_allclose(frames.mean(axis=1), weights @ keys.mean(axis=1), rtol=0, atol=1e-9)
    far = np.abs(np.arange(len(keys))[None, :] - np.arange(len(weights))[:, None] / 12.0) > 2.0
    assert np.all(weights[far] == 0.0)   # no frame's place draws on a key more than two steps away


def test_keys_are_frames_exactly_and_the_frames_never_stand_still(bar):
    """A path through keys on the rim of the domain is snapped to its outline in places; the sequence's
    frames are the keys at the keys and move evenly in between."""
    topology, keys = bar
    order, steps = [0, 1, 2, 3, 4, 5], 8
    manifold, _, frames = sequence_frames(topology, keys, order, False, steps=steps)
    diagonal = sm.bounding_box_diagonal(keys.reshape(-1, 3))
    for i, key in enumerate(order):
        assert np.abs(frames[i * steps] - keys[key]).max() <= 1e-9 * diagonal
    step = np.linalg.norm(np.diff(frames, axis=0), axis=2).max(axis=1)
    assert step.min() > 0.1 * np.median(step)
    domain_path = sm.InterpolatingSpline(manifold.keyframe_points[order]).sample_per_segment(steps)
    assert sampling.samples_outside(manifold, domain_path) > 0   # what the domain path would have done


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("frames", [48, 37, 23])
def test_a_frame_count_that_does_not_divide_into_the_steps_still_shows_every_key(bar, closed, frames):
    """A bake's frame count (48 by default) over keys in order, in equal steps of the path: each key is the
    frame nearest its share of them, exactly, however the count divides."""
    topology, keys = bar
    order = [0, 2, 1, 4, 3]
    manifold = sm.ShapeManifold(topology, keys)
    sequence = sm.KeyframeSequence(len(keys), order, closed)
    weights = sampling.sequence_weights(manifold, sequence, frames=frames)
    steps = frames if closed else frames - 1
    for i, key in enumerate(order):
        nearest = int(np.floor(i * steps / sequence.segment_count + 0.5))   # halves round up
        np.testing.assert_array_equal(weights[nearest], np.eye(len(keys))[key])


def test_shape_change_spacing_gives_even_motion_over_uneven_key_gaps(bar):
    topology, keys = bar
    manifold = sm.ShapeManifold(topology, keys)
    sequence = sm.KeyframeSequence(len(keys), list(range(len(keys))))
    metric = manifold.shape_metric
    even = manifold.sequence_parameters(sequence, 41, sm.PathSpacing.ShapeChange)
    fine = np.linspace(0.0, sequence.segment_count, 4001)
    fine_weights = sequence.weights_along(fine)
    steps = np.diff(fine_weights, axis=0)
    length = np.concatenate([[0.0], np.cumsum(np.sqrt(np.einsum("ij,jk,ik->i", steps, metric, steps)))])
    gaps = np.diff(np.interp(even, fine, length))
    np.testing.assert_allclose(gaps, gaps.mean(), rtol=0.01)
    uniform = np.diff(np.interp(manifold.sequence_parameters(sequence, 41, sm.PathSpacing.Parameter), fine, length))
    assert uniform.max() / uniform.min() > 1.5   # the key gaps are uneven, so uniform steps are not


def test_shape_change_spacing_does_not_jump_through_a_turn_of_the_whole_mesh():
    # Key 1 is key 0 twisted a little, turned by 120 degrees and moved: lengths and angles hardly change,
    # but the frames turn, so spacing by shape change must give that step its share of frames.
    triangles = pm.bar_triangles(SEGMENTS, True)
    topology = sm.MeshTopology.from_polygons((SEGMENTS + 1) * 4, triangles.ravel(), np.full(len(triangles), 3))
    angle = np.radians(120.0)
    turn = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(angle), -np.sin(angle)], [0.0, np.sin(angle), np.cos(angle)]])
    straight = pm.twisted_bar(SEGMENTS, 0)
    keys = np.stack([straight, pm.twisted_bar(SEGMENTS, 5) @ turn.T + [0.5, 0.0, 0.0],
                     pm.twisted_bar(SEGMENTS, 150) @ turn.T + [0.5, 0.0, 0.0]])
    manifold = sm.ShapeManifold(topology, keys)
    sequence = sm.KeyframeSequence(len(keys), [0, 1, 2])
    frames, _ = manifold.sample_sequence(sequence, manifold.sequence_parameters(sequence, 31, sm.PathSpacing.ShapeChange))
    steps = np.linalg.norm(np.diff(frames, axis=0), axis=2).max(axis=1)
    assert steps.max() <= 3.0 * np.median(steps), np.round(steps / np.median(steps), 2)


def test_free_paths_can_be_spaced_by_shape_change(bar):
    topology, keys = bar
    manifold = sm.ShapeManifold(topology, keys)
    path = sm.InterpolatingSpline(0.5 * manifold.keyframe_points[[0, 2, 4]])
    parameters = manifold.path_parameters(path, 9, sm.PathSpacing.ShapeChange)
    assert parameters[0] == 0.0 and parameters[-1] == path.segment_count and np.all(np.diff(parameters) > 0)
    with pytest.raises(ValueError, match="ShapeChange"):
        path.sample(9, sm.PathSpacing.ShapeChange)


def test_keys_at_their_frames_give_a_steady_motion_its_steady_frames():
    # A bar twisting at 15 degrees a frame, keyed at uneven frames: the frames at every whole frame, timed by
    # the keys' frames, twist as the motion does; with the keys' gaps ignored (each segment in equal steps),
    # the twist runs fast through the short gaps and slow through the long ones.
    triangles = pm.bar_triangles(SEGMENTS, True)
    topology = sm.MeshTopology.from_polygons((SEGMENTS + 1) * 4, triangles.ravel(), np.full(len(triangles), 3))
    key_frames = [0, 1, 4, 5, 9]
    keys = np.stack([pm.twisted_bar(SEGMENTS, 15 * frame) for frame in key_frames])
    manifold = sm.ShapeManifold(topology, keys)
    order = list(range(len(keys)))
    timed = sm.KeyframeSequence(len(keys), order, False, key_frames)
    parameters = sampling.sequence_parameters(manifold, timed, every_frame=True)
    np.testing.assert_array_equal(parameters[key_frames], order)   # every key on its frame
    untimed = sm.KeyframeSequence(len(keys), order, False)

    def twist_error(sequence):
        frames, _ = manifold.sample_sequence(sequence, parameters)
        return max(abs(pm.bar_end_twist_degrees(frame) - 15 * f) for f, frame in enumerate(frames))

    timed_error, untimed_error = twist_error(timed), twist_error(untimed)
    assert timed_error < 0.25 * untimed_error and untimed_error > 2.0, (timed_error, untimed_error)


def test_frames_at_every_whole_frame_of_the_keys_times():
    open_sequence = sm.KeyframeSequence(3, [0, 1, 2], False, [10, 13, 14.5])
    np.testing.assert_allclose(sampling.whole_frames(open_sequence), [0, 1 / 3, 2 / 3, 1, 5 / 3])
    closed = sm.KeyframeSequence(3, [0, 1, 2], True, [10, 12, 13, 16])
    np.testing.assert_allclose(sampling.whole_frames(closed), [0, 0.5, 1, 2, 2 + 1 / 3, 2 + 2 / 3])
    with pytest.raises(ValueError, match="need a keyframe sequence"):
        sampling.frames_of(None, sm.InterpolatingSpline(np.eye(2), False), every_frame=True)


@pytest.mark.parametrize("closed", [False, True])
def test_the_whole_frame_count_is_the_frames_that_fall_within_the_keys_times(closed):
    """Whole (integer), fractional and rounding-level spans: the frames first + 0, 1, 2, ... up to the last
    time (open) or before it (closed), counted one by one."""
    rng = np.random.default_rng(7)
    spans = [1.0, 3.0, 2.5, 0.25, 7.0 + 1e-12, 7.0 - 1e-12, *rng.uniform(0.1, 30.0, 20)]
    for first, span in zip(rng.uniform(-50.0, 50.0, len(spans)), spans):
        times = [first, first + span]
        within = [k for k in range(int(span) + 3) if (k < span - 1e-9 if closed else k <= span + 1e-9)]
        assert sampling.whole_frame_count(times, closed) == len(within), (times, closed)


def test_a_key_twice_in_a_row_holds_its_shape_and_the_motion_eases_into_and_out_of_it(bar):
    topology, keys = bar
    _, weights, frames = sequence_frames(topology, keys, [0, 2, 2, 4], False, steps=8)
    np.testing.assert_array_equal(weights[8:17], np.tile(np.eye(len(keys))[2], (9, 1)))   # the picture's point stays too
    diagonal = sm.bounding_box_diagonal(keys[0])
    held = np.abs(frames[8:17] - keys[2]).max(axis=(1, 2))
    assert held.max() <= 1e-9 * diagonal, held
    steps = np.linalg.norm(np.diff(frames, axis=0), axis=2).max(axis=1)
    # coming to rest and leaving from rest: the steps next to the hold are the smallest of their segments
    assert steps[7] < 0.5 * steps[:7].max() and steps[16] < 0.5 * steps[17:].max(), steps


@pytest.mark.parametrize("order, closed, message", [
    ([0], False, "at least 2 keys"),
    ([0, 9], False, "outside"),
    ([0, 1, 0], True, "do not repeat"),
])
def test_bad_orders_are_refused_by_name(order, closed, message):
    with pytest.raises(ValueError, match=message):
        sm.KeyframeSequence(6, order, closed)


def test_weights_must_fit_the_manifold(bar):
    topology, keys = bar
    manifold = sm.ShapeManifold(topology, keys)
    with pytest.raises(ValueError, match="n"):
        manifold.sample_weights(np.ones((2, 5)) / 5)
    with pytest.raises(ValueError, match="NaN"):
        manifold.sample_weights(np.full((1, 6), np.nan))
    with pytest.raises(ValueError, match="keyframes"):
        manifold.sequence_parameters(sm.KeyframeSequence(4, [0, 1]), 5)


def local_keys(topology, rest):
    """(4, #V, 3) keys of a grid: rest, its left part bent, both parts, its right part bent (as a face rig's
    brows and mouth keys), so that each segment of the keys in order has a part its two keys agree on."""
    x = rest[:, 0]
    share = (x - x.min()) / np.ptp(x)
    bump = np.zeros_like(rest)
    bump[:, 2] = 0.1 * np.ptp(rest[:, 0]) * np.sin(np.pi * (rest[:, 1] - rest[:, 1].min()) / np.ptp(rest[:, 1]))
    left = rest + bump * np.clip((0.4 - share) / 0.2, 0.0, 1.0)[:, None]
    right = rest - bump * np.clip((share - 0.6) / 0.2, 0.0, 1.0)[:, None]
    return np.stack([rest, left, left + right - rest, right])


def agreed_drift(topology, keys, parameters, frames):
    """Largest distance over the frames of a vertex that its segment's two keys agree on, with all its
    neighbours (a part they agree on, not a point of a moving part that happens to stay), from them; a
    vertex on no edge has no shape to keep and follows the sequence's weights."""
    edges = topology.edges
    worst = 0.0
    for frame, parameter in zip(frames, parameters):
        segment = min(int(parameter), len(keys) - 2)
        same = np.all(keys[segment] == keys[segment + 1], axis=1)
        agreed = np.zeros(len(same), dtype=bool)
        agreed[edges.ravel()] = True
        agreed[edges[~(same[edges[:, 0]] & same[edges[:, 1]])].ravel()] = False
        if agreed.any():
            worst = max(worst, float(np.linalg.norm(frame[agreed] - keys[segment][agreed], axis=1).max()))
    return worst


@pytest.fixture(scope="module")
def rig():
    """(topology, keys) of local_keys() on an open grid."""
    mesh = pm.cloth(12, 16)
    return mesh.topology(), local_keys(mesh.topology(), mesh.positions)


def test_what_two_consecutive_keys_agree_on_stays_still_between_them(rig):
    """(tests/native/shape_manifold_test.cpp checks it over every mesh family.)"""
    topology, keys = rig
    manifold = sm.ShapeManifold(topology, keys)
    sequence = sm.KeyframeSequence(4, [0, 1, 2, 3])
    parameters = sequence.parameters_per_segment(8)
    along, _ = manifold.sample_sequence(sequence, parameters)
    weights_alone, _ = manifold.sample_weights(sequence.weights_along(parameters))
    leaning = agreed_drift(topology, keys, parameters, weights_alone)
    assert leaning > 1e-3 * sm.bounding_box_diagonal(keys[0])
    assert agreed_drift(topology, keys, parameters, along) <= 0.25 * leaning
    for key in range(4):
        np.testing.assert_allclose(along[8 * key], keys[key], rtol=0, atol=1e-9 * sm.bounding_box_diagonal(keys[0]))


def test_a_sequence_preview_is_its_frame_and_the_path_frames_solve_it(rig):
    topology, keys = rig
    manifold = sm.ShapeManifold(topology, keys)
    sequence = sm.KeyframeSequence(4, [0, 2, 1, 3], closed=True)
    path_frames = sampling.frames_of(manifold, sequence, frames=10)
    np.testing.assert_allclose(path_frames.weights, sequence.weights_along(path_frames.parameters), rtol=0, atol=1e-15)
    frames, _ = path_frames.solve(manifold)
    tail, _ = path_frames.solve(manifold, 6, 10)
    np.testing.assert_allclose(tail, frames[6:], rtol=0, atol=1e-9)
    for index in (3, 7):
        preview, _ = manifold.preview_sequence(sequence, path_frames.parameters[index])
        np.testing.assert_allclose(preview, frames[index], rtol=0, atol=1e-9)


def test_blend_along_with_a_still_ratio_of_0_is_the_weights_blend():
    sequence = sm.KeyframeSequence(4, [0, 1, 3, 2])
    parameters = np.linspace(0.0, 3.0, 25)
    values = np.random.default_rng(2).normal(size=(4, 7))
    np.testing.assert_allclose(sequence.blend_along(parameters, values, still_ratio=0.0),
                               sequence.weights_along(parameters) @ values, rtol=0, atol=1e-13)
    agreeing = np.vstack([values[:1], values[:1], values[2:]])   # keys 0 and 1 agree on every column
    np.testing.assert_allclose(sequence.blend_along(parameters[:9], agreeing), np.repeat(values[:1], 9, axis=0),
                               rtol=0, atol=1e-14)


@pytest.mark.parametrize("values, ratio, message", [
    (np.ones((3, 2)), 0.02, "values"),
    (np.ones((4, 2)), -1.0, "still_ratio must be finite and >= 0"),
    (np.ones((4, 2)), np.nan, "still_ratio"),
    (np.full((4, 2), np.nan), 0.02, "NaN"),
])
def test_blend_along_refuses_bad_input_by_name(values, ratio, message):
    with pytest.raises(ValueError, match=message):
        sm.KeyframeSequence(4, [0, 1, 2, 3]).blend_along([0.5], values, still_ratio=ratio)


def test_a_sequence_over_other_keyframes_is_refused(rig):
    topology, keys = rig
    manifold = sm.ShapeManifold(topology, keys)
    with pytest.raises(ValueError, match="runs over 5 keyframes"):
        manifold.sample_sequence(sm.KeyframeSequence(5, [0, 1]), [0.5])
    with pytest.raises(ValueError, match="outside"):
        manifold.preview_sequence(sm.KeyframeSequence(4, [0, 1]), 1.5)
