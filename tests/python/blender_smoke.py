"""Run inside Blender by test_import.py:
    blender -b --factory-startup --python-exit-code 1 --python tests/python/blender_smoke.py

Builds a mesh with bpy, reads it back in Blender's own array layout (float32 positions, int32 loop
vertex indices and loop totals), and round-trips it through shape_manifold. Prints one marker line
with the computed values; any exception makes Blender exit with code 1.
"""

import pathlib
import sys

# Blender ignores PYTHONPATH: put the package (and the test helpers) on sys.path here.
TESTS_DIR = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(TESTS_DIR.parents[1] / "python"))
sys.path.insert(0, str(TESTS_DIR))

import bpy  # noqa: E402
import numpy as np  # noqa: E402

import procedural_meshes  # noqa: E402
import shape_manifold as sm  # noqa: E402


def blender_mesh(mesh):
    """A bpy mesh datablock holding a procedural PolygonMesh."""
    polygons = np.split(mesh.corner_vertices, np.cumsum(mesh.polygon_sizes)[:-1])
    data = bpy.data.meshes.new(mesh.name)
    data.from_pydata(mesh.positions.tolist(), [], [polygon.tolist() for polygon in polygons])
    data.update()
    return data


def blender_arrays(data):
    """Positions, corner vertices and polygon sizes exactly as an add-on reads them with foreach_get."""
    positions = np.empty(3 * len(data.vertices), dtype=np.float32)
    data.vertices.foreach_get("co", positions)
    corners = np.empty(len(data.loops), dtype=np.int32)
    data.loops.foreach_get("vertex_index", corners)
    sizes = np.empty(len(data.polygons), dtype=np.int32)
    data.polygons.foreach_get("loop_total", sizes)
    return positions.reshape(-1, 3), corners, sizes


positions, corners, sizes = blender_arrays(blender_mesh(procedural_meshes.cube()))
topology = sm.MeshTopology.from_polygons(len(positions), corners, sizes)
rebuilt, report = sm.Reconstructor(topology).reconstruct(sm.mesh_features(topology, positions), positions)
error = sm.max_distance_after_alignment(rebuilt, positions)
print(f"SHAPE_MANIFOLD_BLENDER_OK python={sys.version_info.major}.{sys.version_info.minor} "
      f"edge_count={topology.edge_count} round_trip_error={error:.3e}")
