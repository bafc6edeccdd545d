"""A face rig's keys move part of the face, each fading out smoothly across the mesh (a painted vertex
group): the keys in order must not crease the face where a key fades out. Sampling them once put a
crease along the edge of a fading key, in the vertex-space blend the frames are placed on
(KeyframeSequence.blend_along's share of a key's velocity broke off inside the falloff): the most bent
strip across the fade bent 12 to 13 times as much as the median strip. The vertex blend's still ratio
that takes it to 4.4 (as much as inside the smile) tears a whole expression's closed lips
(test_face_keys_in_order.py); the one used, a compromise, takes it to about 8.
"""

import numpy as np

import shape_manifold as sm

from conftest import dataset_pose_files


def smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def bend(topology, positions):
    """(#V,) length of each vertex's umbrella Laplacian: how sharply the surface bends there."""
    edges = np.asarray(topology.edges)
    sums = np.zeros_like(positions)
    np.add.at(sums, edges[:, 0], positions[edges[:, 1]])
    np.add.at(sums, edges[:, 1], positions[edges[:, 0]])
    degree = np.bincount(edges.ravel(), minlength=len(positions))[:, None]
    return np.linalg.norm(sums / np.maximum(degree, 1) - positions, axis=1)


def face_rig():
    """(topology, keys, distance from the mouth's centre): face-poses' poses aligned on 1.obj, the rest; a
    face rig's keys in order, each a pose's change on part of the rest face as a painted vertex group
    limits it: the lower face opening (3.obj), the brows rising (7.obj), a smile on a round patch about
    the mouth fading out from 0.2 to 0.45 of the face's units away (4.obj), the jaw wider (5.obj on the
    lower face over the first key) and a whole expression (9.obj)."""
    files = {path.stem: path for path in dataset_pose_files("face-poses")}
    rest, corners, sizes = sm.read_mesh(files["1"])
    topology = sm.MeshTopology.from_polygons(len(rest), corners, sizes)
    pose = {name: sm.align_pieces(topology, sm.read_mesh(files[name])[0], rest) for name in ("3", "4", "5", "7", "9")}
    height = rest[:, 1]
    mouth_distance = np.linalg.norm(rest[:, :2] - np.array([0.0, -0.12]), axis=1)
    lower, upper = smoothstep((0.20 - height) / 0.22)[:, None], smoothstep((height - 0.60) / 0.20)[:, None]
    round_patch = smoothstep((0.45 - mouth_distance) / 0.25)[:, None]
    mouth_open = rest + (pose["3"] - rest) * lower
    keys = np.stack([rest, mouth_open, rest + (pose["7"] - rest) * upper, rest + (pose["4"] - rest) * round_patch,
                     mouth_open + 0.6 * (pose["5"] - rest) * lower, pose["9"]])
    return topology, keys, mouth_distance


def test_keys_in_order_do_not_crease_where_a_key_fades_out():
    topology, keys, distance = face_rig()
    manifold = sm.ShapeManifold(topology, keys)
    sequence = sm.KeyframeSequence(len(keys), list(range(len(keys))))
    frames, _ = manifold.sample_sequence(sequence, sequence.parameters_per_segment(8))
    front = keys[0][:, 2] > 0.2
    strips = [front & (distance >= r) & (distance < r + 0.02) for r in np.arange(0.36, 0.56, 0.02)]   # across the smile's outer edge
    rest = bend(topology, keys[0])
    worst = 0.0
    for frame in frames:
        change = np.abs(bend(topology, frame) - rest)
        means = np.array([change[strip].mean() for strip in strips])
        worst = max(worst, means.max() / np.median(means))
    assert worst < 9.5, f"a strip across the fade bends {worst:.2f} times the median strip's change"
