"""Large rotations: a bar twisted by 0 and by 270 degrees, blended 50/50.

Blending the features must give a bar twisted by about 135 degrees with its cross-sections intact,
where blending the vertices collapses them (the motivation of the feature space, paper section 3).
"""

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm

SEGMENTS = 40
TWIST_DEGREES = 270.0
MODES = [sm.ReconstructionMode.Fast, sm.ReconstructionMode.Accurate]
# Accurate mode meets the product's large-rotation target (lengths within 1 %). Fast mode's linear
# frame solve is a preview: with every quad split along the same diagonal, the blended diagonal
# angles are far from realisable and it overshoots the twist (about 152 degrees, lengths 1.02 % off).
LENGTH_TOLERANCE = {sm.ReconstructionMode.Fast: 0.02, sm.ReconstructionMode.Accurate: 0.01}
TWIST_TOLERANCE_DEGREES = {sm.ReconstructionMode.Fast: 20.0, sm.ReconstructionMode.Accurate: 5.0}
TRIANGULATIONS = {"same_diagonals": False, "alternating_diagonals": True}


def twist_keyframes(alternate_diagonals):
    """Topology, the two keyframe poses (straight, twisted) and their features."""
    topology = sm.MeshTopology.from_triangles(4 * (SEGMENTS + 1), pm.bar_triangles(SEGMENTS, alternate_diagonals))
    poses = np.stack([pm.twisted_bar(SEGMENTS, 0.0), pm.twisted_bar(SEGMENTS, TWIST_DEGREES)])
    return topology, poses, sm.pose_features(topology, poses)


def test_bar_measures():
    assert pm.bar_end_twist_degrees(pm.twisted_bar(SEGMENTS, 0.0)) == pytest.approx(0.0, abs=1e-9)
    assert pm.bar_end_twist_degrees(pm.twisted_bar(SEGMENTS, 135.0)) == pytest.approx(135.0, abs=1e-9)
    assert pm.bar_end_twist_degrees(pm.twisted_bar(SEGMENTS, TWIST_DEGREES)) == pytest.approx(-90.0, abs=1e-9)
    assert pm.bar_end_size(pm.twisted_bar(SEGMENTS, 77.0)) == pytest.approx(np.sqrt(0.5), rel=1e-12)


@pytest.mark.parametrize("triangulation", TRIANGULATIONS)
@pytest.mark.parametrize("mode", MODES, ids=lambda mode: mode.name)
def test_feature_blend_turns_half_way_without_collapsing(triangulation, mode):
    topology, poses, features = twist_keyframes(TRIANGULATIONS[triangulation])
    blend, reference = 0.5 * (features[0] + features[1]), 0.5 * (poses[0] + poses[1])
    positions, report = sm.reconstruct_mesh(topology, blend, reference, sm.ReconstructionOptions(mode=mode))
    twist = pm.bar_end_twist_degrees(positions)
    size_ratio = pm.bar_end_size(positions) / pm.bar_end_size(poses[0])
    summary = (f"{mode.name}, {triangulation}: twist {twist:.1f} degrees, max relative length error "
               f"{report.max_relative_length_error:.4f}, end size ratio {size_ratio:.3f}, energy {report.energy:.3g}")
    assert report.max_relative_length_error <= LENGTH_TOLERANCE[mode], summary
    assert twist == pytest.approx(TWIST_DEGREES / 2.0, abs=TWIST_TOLERANCE_DEGREES[mode]), summary
    assert size_ratio == pytest.approx(1.0, abs=0.02), summary


def test_vertex_blend_collapses_the_cross_section():
    _, poses, _ = twist_keyframes(alternate_diagonals=False)
    linear = 0.5 * (poses[0] + poses[1])
    # The end ring averages itself with its copy turned by 270 degrees: |1 + e^(i 270)| / 2 = cos 45.
    assert pm.bar_end_size(linear) / pm.bar_end_size(poses[0]) == pytest.approx(np.cos(np.radians(45.0)), abs=1e-9)
    assert pm.bar_end_twist_degrees(linear) == pytest.approx(-45.0, abs=1e-9)  # and turns the wrong way
