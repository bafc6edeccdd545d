"""A Cancellation stops frames being solved from another thread (a bake's Esc, a Ctrl+C): every solving
entry point takes one, raises Cancelled once it is requested, and is unchanged by one that is not."""

import threading

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm

MODES = [sm.ReconstructionMode.Fast, sm.ReconstructionMode.Accurate]


def bent_cloth(rows, columns):
    """(topology, (4, #V, 3) keys): a cloth bent further and further."""
    cloth = pm.cloth(rows, columns)
    topology = sm.MeshTopology.from_polygons(len(cloth.positions), cloth.corner_vertices, cloth.polygon_sizes)
    return topology, np.stack([pm.bend(cloth.positions, amount) for amount in (0.0, 0.3, 0.7, 1.2)])


def options(mode):
    settings = sm.ShapeManifoldOptions()
    settings.reconstruction.mode = mode
    return settings


def solves(manifold, topology, keys, mode):
    """{entry point: function(cancellation) solving frames through it}."""
    sequence = sm.KeyframeSequence(len(keys), list(range(len(keys))))
    weights = np.array([[0.5, 0.5, 0.0, 0.0], [0.0, 0.3, 0.7, 0.0]])
    features = sm.pose_features(topology, keys[:2]).mean(axis=0)
    reconstruction = sm.ReconstructionOptions()
    reconstruction.mode = mode
    return {
        "sample": lambda cancellation: manifold.sample(np.asarray(manifold.keyframe_points[:2]), 0, cancellation)[0],
        "sample_weights": lambda cancellation: manifold.sample_weights(weights, 0, cancellation)[0],
        "sample_sequence": lambda cancellation: manifold.sample_sequence(sequence, [0.5, 1.5], 0, cancellation)[0],
        "reconstruct": lambda cancellation: sm.Reconstructor(topology, reconstruction).reconstruct(
            features, keys[:2].mean(axis=0), cancellation=cancellation)[0],
        "reconstruct_sequence": lambda cancellation: sm.reconstruct_sequence(
            sm.Reconstructor(topology, reconstruction), features[None], keys[:2].mean(axis=0)[None], 0, cancellation)[0],
    }


@pytest.mark.parametrize("mode", MODES, ids=lambda mode: mode.name)
def test_a_requested_cancellation_raises_cancelled_and_an_unrequested_one_changes_nothing(mode):
    topology, keys = bent_cloth(6, 7)
    manifold = sm.ShapeManifold(topology, keys, options(mode))
    requested, unrequested = sm.Cancellation(), sm.Cancellation()
    requested.request()
    assert requested.requested and not unrequested.requested
    for name, solve in solves(manifold, topology, keys, mode).items():
        with pytest.raises(sm.Cancelled):
            solve(requested)
        np.testing.assert_array_equal(solve(unrequested), solve(None), err_msg=name)


def test_a_request_from_another_thread_stops_an_accurate_bake_under_way():
    topology, keys = bent_cloth(40, 40)
    manifold = sm.ShapeManifold(topology, keys, options(sm.ReconstructionMode.Accurate))
    sequence = sm.KeyframeSequence(len(keys), list(range(len(keys))))
    parameters = np.linspace(0.0, 3.0, 400)   # minutes of accurate frames, were they all solved
    cancellation = sm.Cancellation()
    threading.Timer(0.3, cancellation.request).start()
    with pytest.raises(sm.Cancelled):
        manifold.sample_sequence(sequence, parameters, 0, cancellation)
