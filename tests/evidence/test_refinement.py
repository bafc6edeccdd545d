"""refinement.refine_midpoints: every triangle split in four, all poses alike, the surface unchanged."""

import numpy as np
import pytest

import procedural_meshes
from evidence import measures
from evidence.refinement import refine_midpoints


def poses_of(mesh):
    return np.stack([mesh.positions, procedural_meshes.bend(mesh.positions, 0.8)])


@pytest.mark.parametrize("mesh", [procedural_meshes.icosphere(1), procedural_meshes.cloth(3, 4)], ids=lambda m: m.name)
def test_counts_and_midpoints(mesh):
    triangles = mesh.topology().triangles
    edges = mesh.topology().edges
    poses = poses_of(mesh)
    refined, refined_triangles = refine_midpoints(poses, triangles)
    vertex_count = len(mesh.positions)
    assert refined.shape == (2, vertex_count + len(edges), 3)
    assert refined_triangles.shape == (4 * len(triangles), 3)
    np.testing.assert_array_equal(refined[:, :vertex_count], poses)
    # Every new vertex is the midpoint of some edge of the original mesh, in every pose.
    midpoints = 0.5 * (poses[:, edges[:, 0]] + poses[:, edges[:, 1]])
    ordered = np.lexsort(midpoints[0].T[::-1])
    found = np.lexsort(refined[0, vertex_count:].T[::-1])
    np.testing.assert_allclose(refined[:, vertex_count:][:, found], midpoints[:, ordered], atol=1e-15)


def test_a_closed_surface_stays_closed_with_the_same_volume():
    sphere = procedural_meshes.icosphere(2)
    poses = poses_of(sphere)
    triangles = sphere.topology().triangles
    refined, refined_triangles = refine_midpoints(poses, triangles)
    assert measures.is_closed(refined_triangles)
    np.testing.assert_allclose(measures.signed_volume(refined, refined_triangles),
                               measures.signed_volume(poses, triangles), rtol=1e-12)


def test_bad_input():
    sphere = procedural_meshes.icosphere(0)
    triangles = sphere.topology().triangles
    with pytest.raises(ValueError, match="poses must have shape"):
        refine_midpoints(sphere.positions, triangles)
    with pytest.raises(ValueError, match="outside"):
        refine_midpoints(sphere.positions[None], triangles + 100)
    with pytest.raises(ValueError, match="integer"):
        refine_midpoints(sphere.positions[None], triangles.astype(float))
