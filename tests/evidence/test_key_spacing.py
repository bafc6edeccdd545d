"""key_spacing.py: keys of a closed cycle at every phase, and the cycle against itself shifted."""

import numpy as np

import procedural_meshes as pm
from evidence import key_spacing


def waving_cloth(frames=24, strides=1):
    """(cycle (frames, #V, 3), corners, sizes): a cloth whose two bends wave out of phase, `strides` times
    round the cycle (no two frames of a stride alike)."""
    mesh = pm.cloth(4, 6)
    x, y = mesh.positions[:, 0], mesh.positions[:, 1]
    cycle = []
    for f in range(frames):
        angle = 2 * np.pi * strides * f / frames
        pose = mesh.positions.copy()
        pose[:, 2] += 0.3 * np.sin(angle) * x**2 + 0.2 * np.cos(angle) * y**2
        cycle.append(pose)
    return np.stack(cycle), mesh.corner_vertices, mesh.polygon_sizes


def test_a_phase_takes_its_keys_from_its_own_frames():
    cycle, corners, sizes = waving_cloth()
    case = key_spacing.phase_case(cycle, corners, sizes, 4, 3)
    np.testing.assert_array_equal(case.keyframes, np.roll(cycle, -3, axis=0)[::4])
    np.testing.assert_array_equal(case.truth[0], cycle[3])
    assert case.closed and len(case.keyframes) == 6


def test_keys_dense_on_a_smooth_cycle_are_followed_closer_than_by_the_linear_blend():
    cycle, corners, sizes = waving_cloth()
    for phase in (0, 1, 2):
        result = key_spacing.distances(key_spacing.phase_case(cycle, corners, sizes, 3, phase))
        assert result["vertex_c2"] < 0.5 * result["linear"], result
        assert result["ours"] < 0.5 * result["linear"], result


def test_a_cycle_of_two_strides_repeats_after_half_of_it():
    cycle, _, _ = waving_cloth(strides=2)
    assert key_spacing.self_distance(cycle, 12) < 1e-9
    assert key_spacing.self_distance(cycle, 6) > 0.05
