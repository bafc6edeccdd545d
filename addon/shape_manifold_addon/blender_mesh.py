"""Blender mesh data <-> numpy arrays, in bulk only (foreach_get / foreach_set), never per vertex."""

import numpy as np

# Names the add-on asks for when it adds its own shape keys: the live preview, and one key per baked frame
# (SM_bake_0001, ...). Blender appends .001 where a user's key already has the name; the add-on records
# the names it got (baking.py), and never takes a key for its own by its name.
PREVIEW_KEY = "Shape Manifold Preview"
BAKE_PREFIX = "SM_bake_"
# The Mesh Cache modifier the PC2 option adds.
CACHE_MODIFIER = "Shape Manifold Cache"


def bake_key_name(index):
    """Name asked for the bake key of frame `index` (0-based): SM_bake_0001 for the first."""
    return f"{BAKE_PREFIX}{index + 1:04d}"


def polygons(mesh):
    """(corner_vertices, polygon_sizes) int32 arrays in Blender's layout, for MeshTopology.from_polygons."""
    corners = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", corners)
    sizes = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_total", sizes)
    return corners, sizes


def vertex_positions(mesh):
    """(#V, 3) float64 positions of the mesh's vertices (the Basis in Object Mode)."""
    buffer = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", buffer)
    return buffer.reshape(-1, 3).astype(np.float64)


def key_positions(key_block):
    """(#V, 3) float64 coordinates stored in a shape key."""
    buffer = np.empty(3 * len(key_block.data), dtype=np.float32)
    key_block.data.foreach_get("co", buffer)
    return buffer.reshape(-1, 3).astype(np.float64)


def set_key_positions(key_block, positions):
    """Writes (#V, 3) coordinates into a shape key."""
    key_block.data.foreach_set("co", np.ascontiguousarray(positions, dtype=np.float32).ravel())


def vertex_group_weights(obj, name):
    """(#V,) float64 weights of the object's vertex group `name` (0 where a vertex is not in it), or None if
    the object has no such group. Blender 3.4 gives vertex-group weights per vertex only, not in bulk."""
    group = obj.vertex_groups.get(name)
    if group is None:
        return None
    weights = np.zeros(len(obj.data.vertices))
    for vertex in obj.data.vertices:
        for element in vertex.groups:
            if element.group == group.index:
                weights[vertex.index] = element.weight
    return weights


def shown_key_positions(obj, key_block):
    """(#V, 3) float64 shape that a shape key shows when it alone is at value 1, as Blender blends relative
    keys: the reference key plus the key's difference from its relative key, scaled by its vertex group's
    weights (a group the object lacks scales nothing, as in Blender). Muting does not matter."""
    shape_keys = obj.data.shape_keys
    reference = shape_keys.reference_key
    positions = key_positions(key_block)
    if not shape_keys.use_relative or key_block == reference:
        return positions
    relative = key_block.relative_key
    weights = vertex_group_weights(obj, key_block.vertex_group) if key_block.vertex_group else None
    if relative == reference and weights is None:
        return positions
    difference = positions - key_positions(relative)
    if weights is not None:
        difference *= weights[:, None]
    return key_positions(reference) + difference


def keyframe_stack(obj, names):
    """(n, #V, 3) float64 shapes of the object's named shape keys (shown_key_positions()), in the order given."""
    blocks = obj.data.shape_keys.key_blocks
    return np.stack([shown_key_positions(obj, blocks[name]) for name in names])


def ensure_key(obj, name):
    """The object's shape key `name`, created from the Basis (not the mix) if missing; value left as is."""
    blocks = obj.data.shape_keys.key_blocks
    block = blocks.get(name)
    if block is None:
        block = obj.shape_key_add(name=name, from_mix=False)
    return block


def evaluated_positions(obj, depsgraph):
    """(#V, 3) float64 positions of the evaluated mesh (shape keys, modifiers) in object space."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        return vertex_positions(mesh)
    finally:
        evaluated.to_mesh_clear()
