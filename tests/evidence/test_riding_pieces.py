"""riding_pieces.py: cards carried by a surface's vertices keep to it when carried, drift when not."""

import numpy as np

import procedural_meshes as pm
from evidence import riding_pieces


def bending_cloth_keys():
    """(keys (4, #V, 3), corners, sizes): a cloth bending further at each key, so that between keys its
    rebuilt surface stands off the vertex blend."""
    mesh = pm.cloth(10, 12)
    keys = np.stack([pm.bend(mesh.positions, amount) if amount else mesh.positions for amount in (0.0, 1.5, 3.0, 4.5)])
    return keys, mesh.corner_vertices, mesh.polygon_sizes


def test_cards_sit_above_their_vertices_in_every_key():
    keys, corners, sizes = bending_cloth_keys()
    carriers = np.array([5, 40, 77])
    carded, carded_corners, carded_sizes = riding_pieces.with_cards(keys, corners, sizes, carriers)
    assert carded.shape == (4, keys.shape[1] + 12, 3) and len(carded_sizes) == len(sizes) + 3
    np.testing.assert_allclose(carded[:, keys.shape[1]::4] - keys[:, carriers], np.tile([0, 0, riding_pieces.GAP], (4, 3, 1)))


def test_carried_cards_keep_to_the_surface_and_keys_stay_exact():
    keys, corners, sizes = bending_cloth_keys()
    carriers = np.arange(13, keys.shape[1], 17)
    carried = riding_pieces.gap_change(keys, corners, sizes, carriers, carry=True, frames_per_step=4)
    alone = riding_pieces.gap_change(keys, corners, sizes, carriers, carry=False, frames_per_step=4)
    assert alone["gap_change"].max() > 0.1 * riding_pieces.GAP, "the test needs cards that drift on their own"
    assert carried["gap_change"].max() < 0.25 * alone["gap_change"].max()
    assert max(carried["keyframe_error"], alone["keyframe_error"]) < 1e-9
