"""local_keys.py: keys that move the upper and the lower part of a shape only, and how far the rest sways."""

import numpy as np

import procedural_meshes as pm
from evidence import local_keys


def tall_cloth_keys():
    """A wavy cloth, its rows along y (the height), and two poses that push it out of its plane everywhere."""
    mesh = pm.cloth(40, 4)
    rest = mesh.positions
    topology = mesh.topology()
    first, second = rest.copy(), rest.copy()
    first[:, 2] += 0.3 * rest[:, 1] ** 2
    second[:, 2] -= 0.2 * (rest[:, 1] - rest[:, 1].min()) * rest[:, 0]
    return topology, rest, first, second


def test_each_key_moves_its_own_part_and_the_band_between_is_untouched():
    topology, rest, first, second = tall_cloth_keys()
    keys, untouched = local_keys.local_keys(topology, rest, first, second)
    share = (rest[:, 1] - rest[:, 1].min()) / np.ptp(rest[:, 1])
    np.testing.assert_array_equal(keys[0], rest)
    np.testing.assert_array_equal(keys[1][share <= local_keys.BROWS_BAND[0]], rest[share <= local_keys.BROWS_BAND[0]])
    np.testing.assert_array_equal(keys[3][share >= local_keys.MOUTH_BAND[1]], rest[share >= local_keys.MOUTH_BAND[1]])
    np.testing.assert_allclose(keys[2], keys[1] + keys[3] - rest)
    assert untouched.any()
    assert np.all((share[untouched] >= local_keys.MOUTH_BAND[1]) & (share[untouched] <= local_keys.BROWS_BAND[0]))


def test_held_untouched_vertices_do_not_sway():
    topology, rest, first, second = tall_cloth_keys()
    keys, untouched = local_keys.local_keys(topology, rest, first, second)
    held = local_keys.sway(topology, keys, untouched, hold=True, frames_per_step=4)
    free = local_keys.sway(topology, keys, untouched, hold=False, frames_per_step=4)
    assert held["untouched_sway"] <= 1e-12
    assert free["untouched_sway"] >= 1e-3, "unheld, the band sways on these keys"
    assert held["seconds_per_frame"] > 0.0
    assert 0.0 < held["from_vertex_blend"] < 0.5 and 0.0 < free["from_vertex_blend"] < 0.5
