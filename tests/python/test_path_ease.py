"""ease_ends: an open path's frames start from rest and come to rest, every key on the frame it had;
a closed path loops and is left as it is."""

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm
from shape_manifold import sampling

SEGMENTS = 10


@pytest.fixture(scope="module")
def manifold():
    """A bar twisting further at every one of 5 keys while it travels along y."""
    triangles = pm.bar_triangles(SEGMENTS, True)
    topology = sm.MeshTopology.from_polygons((SEGMENTS + 1) * 4, triangles.ravel(), np.full(len(triangles), 3))
    keys = np.stack([pm.twisted_bar(SEGMENTS, degrees) + [0.0, 0.5 * k, 0.0] for k, degrees in enumerate((0, 50, 120, 200, 260))])
    return sm.ShapeManifold(topology, keys)


def paths(manifold, closed):
    """The two kinds of path through the keys 0, 2, 1, 3, 4: in order, and as a domain spline through their points."""
    order = [0, 2, 1, 3, 4]
    return {"sequence": sm.KeyframeSequence(manifold.keyframe_count, order, closed),
            "domain": sm.InterpolatingSpline(np.asarray(manifold.keyframe_points)[order], closed)}


def frame_steps(manifold, path_frames):
    """Largest vertex move from each frame to the next, (m - 1,)."""
    frames, _ = path_frames.solve(manifold)
    return np.linalg.norm(np.diff(frames, axis=0), axis=2).max(axis=1)


@pytest.mark.parametrize("kind", ["sequence", "domain"])
@pytest.mark.parametrize("count", [{"frames_per_segment": 16}, {"frames": 65}, {"frames": 65, "spacing": sm.PathSpacing.ArcLength}],
                         ids=["per segment", "parameter", "arc length"])
def test_an_eased_open_path_starts_and_stops_at_rest_with_every_key_on_its_frame(manifold, kind, count):
    path = paths(manifold, closed=False)[kind]
    plain = sampling.frames_of(manifold, path, **count)
    eased = sampling.frames_of(manifold, path, ease_ends=True, **count)
    assert len(eased) == len(plain)
    on_a_key = np.isclose(plain.weights, 1.0, rtol=0, atol=1e-9).any(axis=1)
    np.testing.assert_allclose(eased.weights[on_a_key], plain.weights[on_a_key], rtol=0, atol=1e-9)
    assert on_a_key[0] and on_a_key[-1]
    before, after = frame_steps(manifold, plain), frame_steps(manifold, eased)
    # 16 frames a segment: e(1/16) = 0.011, 0.18 of the plain first step at even speed.
    assert after[0] < 0.3 * before[0] and after[-1] < 0.3 * before[-1]
    assert np.all(np.diff(after[:3]) > 0), "the motion speeds up out of the first key frame by frame"


@pytest.mark.parametrize("kind", ["sequence", "domain"])
@pytest.mark.parametrize("count", [{"frames_per_segment": 6}, {"frames": 30}], ids=["per segment", "frames"])
def test_a_closed_path_has_no_ends_to_ease(manifold, kind, count):
    path = paths(manifold, closed=True)[kind]
    plain = sampling.frames_of(manifold, path, **count)
    eased = sampling.frames_of(manifold, path, ease_ends=True, **count)
    np.testing.assert_array_equal(eased.weights, plain.weights)


def test_parameters_off_the_path_are_refused():
    with pytest.raises(ValueError, match="outside the path's"):
        sm.ease_path_ends([0.0, 3.5], 3)
    with pytest.raises(ValueError, match="at least 1 segment"):
        sm.ease_path_ends([0.0], 0)
