"""Midpoint refinement of a triangle mesh and all its poses at once (one shared, larger topology).

Used to make large meshes for scaling measurements from a real pose set: one step splits every
triangle into four at its edge midpoints, about 4 times the vertices.
"""

import numpy as np


def refine_midpoints(poses, triangles):
    """(poses (n, #V + #E, 3), triangles (4 #T, 3)): every triangle split at its edge midpoints.

    poses: (n, #V, 3) positions of the same connectivity; triangles: (#T, 3) vertex indices. The
    original vertices keep their indices; midpoint vertex #V + k sits on the k-th edge in increasing
    (min, max) vertex order, and each triangle (a, b, c) becomes (a, ab, ca), (b, bc, ab), (c, ca, bc),
    (ab, bc, ca), keeping its orientation. Raises ValueError on wrong shapes or indices.
    """
    poses = np.asarray(poses, dtype=np.float64)
    triangles = np.asarray(triangles)
    if poses.ndim != 3 or poses.shape[2] != 3:
        raise ValueError(f"poses must have shape (n, #V, 3), got {poses.shape}")
    if triangles.ndim != 2 or triangles.shape[1] != 3 or not np.issubdtype(triangles.dtype, np.integer):
        raise ValueError(f"triangles must be a (#T, 3) integer array, got {triangles.dtype} {triangles.shape}")
    vertex_count = poses.shape[1]
    if triangles.size and (triangles.min() < 0 or triangles.max() >= vertex_count):
        raise ValueError(f"triangles hold a vertex index outside [0, {vertex_count})")
    sides = np.stack([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]], axis=1).astype(np.int64)
    sorted_sides = np.sort(sides, axis=2)
    edges, side_edge = np.unique(sorted_sides.reshape(-1, 2), axis=0, return_inverse=True)
    midpoint = vertex_count + side_edge.reshape(-1, 3)
    ab, bc, ca = midpoint[:, 0], midpoint[:, 1], midpoint[:, 2]
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    refined = np.concatenate([np.column_stack(corners) for corners in
                              ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))]).astype(np.int32)
    midpoints = 0.5 * (poses[:, edges[:, 0]] + poses[:, edges[:, 1]])
    return np.concatenate([poses, midpoints], axis=1), refined
