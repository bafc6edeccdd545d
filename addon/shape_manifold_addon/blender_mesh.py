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


def keyframe_stack(mesh, names):
    """(n, #V, 3) float64 coordinates of the named shape keys, in the order given."""
    blocks = mesh.shape_keys.key_blocks
    return np.stack([key_positions(blocks[name]) for name in names])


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
