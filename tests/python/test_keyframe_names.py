"""named_keyframes: the core's messages about keyframe rows, with the keyframes' names instead; checked on
the messages the core itself raises, not only on strings written here."""

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm

NAMES = ["rest", "walk", "run", "jump"]


@pytest.fixture
def bar():
    triangles = pm.bar_triangles(12, True)
    topology = sm.MeshTopology.from_polygons(len(pm.twisted_bar(12, 0)), triangles.ravel(), np.full(len(triangles), 3))
    return topology, np.stack([pm.twisted_bar(12, degrees) for degrees in (0, 90, 200, 300)])


def core_message(call):
    with pytest.raises((ValueError, RuntimeError)) as raised:
        call()
    return str(raised.value)


def test_keyframes_of_the_same_shape_are_named(bar):
    topology, keyframes = bar
    keyframes[3] = keyframes[1] + [5.0, 0.0, 0.0]   # the same shape, moved: the same features
    message = core_message(lambda: sm.ShapeManifold(topology, keyframes))
    assert "keyframes 1 and 3" in message
    named = sm.named_keyframes(message, NAMES)
    assert "keyframes 'walk' and 'jump'" in named and "1 and 3" not in named


def test_a_closed_sequence_ending_on_its_first_key_names_it(bar):
    message = core_message(lambda: sm.KeyframeSequence(4, [2, 0, 1, 2], True))
    named = sm.named_keyframes(message, NAMES)
    assert "'run'" in named and "keyframe 2" not in named


def test_a_non_finite_keyframe_is_named(bar):
    topology, keyframes = bar
    keyframes[2, 5, 1] = np.nan
    named = sm.named_keyframes(core_message(lambda: sm.ShapeManifold(topology, keyframes)), NAMES)
    assert "keyframe 'run'" in named and "NaN" in named


def test_rows_without_a_name_and_other_numbers_stay():
    assert sm.named_keyframes("keyframe 7 of 3 edges", NAMES) == "keyframe 7 of 3 edges"
    assert sm.named_keyframes("keyframe_points row 1 holds one NaN", NAMES) == \
        "the domain point of keyframe 'walk' holds one NaN"


def test_names_that_read_like_rows_are_put_in_once():
    names = ["pose 2", "keyframe 1", "c", "keyframes 0 and 1"]
    assert sm.named_keyframes("keyframes 0 and 1 have the same feature vector", names) == \
        "keyframes 'pose 2' and 'keyframe 1' have the same feature vector"
    assert sm.named_keyframes("do not repeat keyframe 3; pose 2 holds a NaN", names) == \
        "do not repeat keyframe 'keyframes 0 and 1'; keyframe 'c' holds a NaN"
