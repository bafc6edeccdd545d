"""An object's chosen keyframes, read from Blender once and checked, as one value: their names and
positions, the mesh's polygons and topology, a digest of them all, and which Blender data they came from.
The session (session.py) keeps the last value per object; core builds manifolds from it."""

import hashlib

import numpy as np

from . import blender_mesh
from .errors import UserError


class Keyframes:
    """chosen: the shape key names read, in key order; names (n,) those of distinct shapes, the manifold's
    keyframes (a chosen key with the very coordinates of an earlier one is its twin: twins maps it to that
    one's name); positions (n, #V, 3) float64 of names; corners, sizes the polygons
    (MeshTopology.from_polygons's input); topology; digest identifies all of them; source holds the
    pointers of the mesh and shape keys read; current turns False when Blender reports a change there."""

    def __init__(self, chosen, twins, positions, corners, sizes, topology, source):
        self.chosen = tuple(chosen)
        self.twins = dict(twins)
        self.names = tuple(name for name in self.chosen if name not in self.twins)
        self.positions, self.corners, self.sizes, self.topology = positions, corners, sizes, topology
        self.vertex_count = positions.shape[1]
        self.source = source
        self.current = True
        digest = hashlib.sha1()
        digest.update(corners.tobytes())
        digest.update(sizes.tobytes())
        digest.update(positions.astype(np.float32).tobytes())
        digest.update(repr(sorted(self.twins.items())).encode())
        self.digest = digest.hexdigest()

    def read_from(self, obj):
        """Whether the object still has the mesh, shape keys and vertex count this was read from."""
        return data_pointers(obj) == self.source and len(obj.data.vertices) == self.vertex_count


def data_pointers(obj):
    """(mesh, shape keys) pointers of a mesh object: which Blender data its keyframes live in."""
    key = obj.data.shape_keys
    return (obj.data.as_pointer(), key.as_pointer() if key is not None else 0)


def require_enough(names):
    """Raises UserError unless `names` holds at least 3 different shape keys: fewer span no manifold."""
    if len(set(names)) < 3:
        chosen = ", ".join(repr(n) for n in dict.fromkeys(names)) or "none"
        raise UserError(f"{len(set(names))} keyframe(s) chosen ({chosen}): choose at least 3 shape keys "
                        "(the Basis may be one)")


def twins_of(names, positions):
    """{name: name of the first earlier key with the very same coordinates} of shape keys `names` with
    positions (n, #V, 3): a copy of a key (a duplicated Basis to end a path at rest, a key not sculpted yet)
    is the same keyframe."""
    first_of, twins = {}, {}
    for name, shape in zip(names, positions):
        coordinates = (shape + 0.0).tobytes()   # + 0.0 makes -0.0 and 0.0 the same bytes
        if coordinates in first_of:
            twins[name] = first_of[coordinates]
        else:
            first_of[coordinates] = name
    return twins


def twins_note(twins):
    """A sentence naming the keys that are copies of others, or '' when none is."""
    if not twins:
        return ""
    pairs = ", ".join(f"'{name}' copies '{twin}'" for name, twin in twins.items())
    return f"{pairs}: a copy is the same keyframe as the key it copies"


def read(sm, obj, names):
    """Reads and checks the named shape keys of a mesh object (raises UserError naming the problem)."""
    mesh = obj.data
    require_enough(names)
    if len(mesh.polygons) == 0:
        raise UserError(f"Degenerate mesh: '{obj.name}' has no faces")
    corners, sizes = blender_mesh.polygons(mesh)
    positions = blender_mesh.keyframe_stack(obj, names)
    if not np.all(np.isfinite(positions)):
        raise UserError("A keyframe holds a NaN or infinite coordinate")
    twins = twins_of(names, positions)
    distinct = [i for i, name in enumerate(names) if name not in twins]
    if len(distinct) < 3:
        raise UserError(f"{len(distinct)} different shape(s) among the keyframes chosen ({twins_note(twins)}): "
                        "choose at least 3 shape keys of different shapes")
    positions = positions[distinct]
    topology = _topology(sm, obj, positions, corners, sizes, [names[i] for i in distinct])
    return Keyframes(names, twins, positions, corners, sizes, topology, data_pointers(obj))


def _topology(sm, obj, positions, corners, sizes, names):
    try:
        topology = sm.MeshTopology.from_polygons(len(obj.data.vertices), corners, sizes)
    except ValueError as error:
        raise UserError(f"Degenerate mesh: {error}") from None
    edges = np.asarray(topology.edges)
    scale = max(float(np.ptp(positions[0], axis=0).max()), 0.0)
    if scale == 0.0:
        raise UserError(f"Degenerate mesh: every vertex of '{names[0]}' is at the same place")
    # Doubled vertices that every keyframe keeps together move as one (the manifold joins them); a key that
    # brings two neighbours together alone has a triangle no lengths and angles can rebuild.
    short = np.linalg.norm(positions[:, edges[:, 0]] - positions[:, edges[:, 1]], axis=2) <= 1e-9 * scale
    alone = short & ~short.all(axis=0)
    for name, edges_of_no_length in zip(names, alone):
        if edges_of_no_length.any():
            raise UserError(f"Degenerate mesh: {int(edges_of_no_length.sum())} edge(s) of zero length in shape key "
                            f"'{name}' that other keyframes move apart (merge the doubled vertices)")
    return topology
