"""copy.copy and copy.deepcopy of the value types give independent objects with the same values, so that a
script can vary one setting of a copy (and the native objects that hold no state of a solve can be copied)."""

import copy

import numpy as np
import pytest

import shape_manifold as sm


def options_cases():
    """(object, how to read its value, how to change the copy) for each value type."""
    spline = sm.InterpolatingSpline(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    return [
        (sm.ReconstructionOptions(threads=1, anchor_weight=0.25), lambda o: (o.threads, o.anchor_weight),
         lambda o: setattr(o, "threads", 2)),
        (sm.LayoutOptions(), lambda o: o.neighbours, lambda o: setattr(o, "neighbours", 7)),
        (sm.LoopSurfaceOptions(), lambda o: o.progressive_steps, lambda o: setattr(o, "progressive_steps", 9)),
        (sm.ShapeManifoldOptions(), lambda o: (o.reconstruction.threads, o.relax_layout),
         lambda o: setattr(o.reconstruction, "threads", 1)),
        (spline, lambda s: s.points.tolist(), lambda s: s.append([2.0, 2.0])),
        (sm.KeyframeSequence(4, [0, 2, 1]), lambda s: (s.order, s.closed), None),
        (sm.fit_rigid_motion(np.eye(3), np.eye(3) + [1.0, 2.0, 3.0]), lambda m: m.translation.tolist(), None),
    ]


@pytest.mark.parametrize("copier", [copy.copy, copy.deepcopy], ids=["copy", "deepcopy"])
@pytest.mark.parametrize("case", range(len(options_cases())))
def test_a_copy_has_the_values_and_changes_apart(copier, case):
    original, value, change = options_cases()[case]
    before = value(original)
    duplicate = copier(original)
    assert type(duplicate) is type(original) and duplicate is not original
    assert value(duplicate) == before
    if change is not None:
        change(duplicate)
        assert value(duplicate) != before and value(original) == before
