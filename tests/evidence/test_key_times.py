"""key_times.py: keys of a captured motion at uneven frames, timed by their frames or not."""

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm
from evidence import key_times


def waving_cloth(frames=24):
    """(topology, cycle (frames, #V, 3)): a cloth whose two bends wave out of phase at a steady pace."""
    mesh = pm.cloth(4, 6)
    x, y = mesh.positions[:, 0], mesh.positions[:, 1]
    cycle = []
    for f in range(frames):
        angle = 2 * np.pi * f / frames
        pose = mesh.positions.copy()
        pose[:, 2] += 0.3 * np.sin(angle) * x**2 + 0.2 * np.cos(angle) * y**2
        cycle.append(pose)
    topology = sm.MeshTopology.from_polygons(len(mesh.positions), mesh.corner_vertices, mesh.polygon_sizes)
    return topology, np.stack(cycle)


@pytest.mark.parametrize("closed", [False, True])
def test_keys_at_uneven_frames_are_followed_closer_timed_by_their_frames(closed):
    topology, cycle = waving_cloth()
    result = key_times.distances(topology, cycle, [1, 3, 4, 8, 11, 12, 16, 19], closed)
    assert result["ours"] < 0.85 * result["equal_gaps"], result
    assert result["ours"] < 0.75 * result["linear"], result
    assert result["vertex_c2"] < 0.6 * result["linear"], result


def test_keys_at_even_frames_are_the_same_timed_or_not():
    topology, cycle = waving_cloth()
    result = key_times.distances(topology, cycle, [0, 3, 6, 9, 12, 15, 18, 21], True)
    assert result["ours"] == pytest.approx(result["equal_gaps"], rel=1e-12)
