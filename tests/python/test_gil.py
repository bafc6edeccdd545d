"""The long calls release the GIL, so that Blender's UI (or any Python thread) keeps running meanwhile.

A worker thread makes the call while this thread keeps ticking. Holding the GIL for the whole call
would stop the ticks for its whole duration; released, the longest pause stays a small fraction of it.
"""

import threading
import time

import numpy as np
import pytest

import procedural_meshes
import shape_manifold as sm


def longest_pause_while(call):
    """(duration of call() on a worker thread, longest gap between this thread's ticks meanwhile)."""
    worker = threading.Thread(target=call)
    start = time.perf_counter()
    worker.start()
    last, longest = start, 0.0
    while worker.is_alive():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    worker.join()
    return time.perf_counter() - start, longest


@pytest.fixture(scope="module")
def large_sphere():
    """A mesh whose calls take long enough (tenths of a second) to see a held GIL."""
    mesh = procedural_meshes.icosphere(5)
    return mesh.topology(), mesh.positions


def calls_of(topology, positions):
    features = sm.mesh_features(topology, positions)
    reconstructor = sm.Reconstructor(topology)
    poses = np.repeat(positions[None], 100, axis=0)
    return {"reconstruct": lambda: reconstructor.reconstruct(features, positions),
            "reconstruct_mesh": lambda: sm.reconstruct_mesh(topology, features, positions),
            "reconstruct_sequence": lambda: sm.reconstruct_sequence(reconstructor, features[None], positions[None]),
            "pose_features": lambda: sm.pose_features(topology, poses)}


@pytest.mark.parametrize("name", ["reconstruct", "reconstruct_mesh", "reconstruct_sequence", "pose_features"])
def test_long_calls_release_the_gil(large_sphere, name):
    call = calls_of(*large_sphere)[name]
    duration, pause = longest_pause_while(call)
    assert duration > 0.05, f"{name} took only {duration:.3f} s: too short to tell"
    assert pause < 0.5 * duration, f"{name}: this thread stalled {pause:.3f} s of a {duration:.3f} s call"
