"""A whole-face expression sequence (face-poses, keys in order): the frames must not tear the lips. Its
closed lips are joined by slivers a fraction of an edge wide, which turn over as soon as the two lips'
paths cross; keys in order once slowed the lips' vertices at the keys by different shares (the vertex
blend's still ratio) and tore them into shards that the same keys blended by the sequence's weights
alone, and Blender's linear blend, do not show."""

import numpy as np

import shape_manifold as sm

from conftest import dataset_pose_files


def turned_over(frames, linear, triangles):
    """Triangles of each frame whose normal points more than 90 degrees away from the linear blend's."""
    def normals(positions):
        corners = positions[..., triangles, :]
        return np.cross(corners[..., 1, :] - corners[..., 0, :], corners[..., 2, :] - corners[..., 0, :])
    return int((np.einsum("fij,fij->fi", normals(frames), normals(linear)) < 0.0).sum())


def test_keys_in_order_tear_the_lips_no_more_than_their_weights_alone():
    files = {path.stem: path for path in dataset_pose_files("face-poses")}
    keys = np.stack([sm.read_mesh(files[name])[0] for name in ("_rest", "1", "2", "3")])
    _, corners, sizes = sm.read_mesh(files["1"])
    topology = sm.MeshTopology.from_polygons(keys.shape[1], corners, sizes)
    manifold = sm.ShapeManifold(topology, keys)
    sequence = sm.KeyframeSequence(len(keys), list(range(len(keys))))
    steps = np.arange(1, 8) / 8
    parameters = 1.0 + steps   # between keys 1 and 2, where the mouth opens and the lips part
    linear = (1.0 - steps)[:, None, None] * keys[1] + steps[:, None, None] * keys[2]
    triangles = corners.reshape(-1, 3)
    in_order = turned_over(manifold.sample_sequence(sequence, parameters)[0], linear, triangles)
    by_weights = turned_over(manifold.sample_weights(sequence.weights_along(parameters))[0], linear, triangles)
    assert in_order <= 1.25 * by_weights, f"{in_order} triangle-frames turned over, {by_weights} by the weights alone"
