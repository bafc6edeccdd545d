#pragma once
/// @file mesh_io.h
/// Reading and writing keyframe files: Wavefront OBJ, OFF and PLY (ASCII or binary little-endian).
/// Only positions and polygons are read; vertex order and polygon order are kept exactly.

#include "shape_manifold/mesh_topology.h"

#include <string>
#include <vector>

namespace shape_manifold {

/// A polygon mesh as files and Blender hold it.
struct PolygonMesh {
  Points positions;                 ///< #V x 3
  std::vector<int> corner_vertices; ///< every polygon's corner indices, one polygon after another
  std::vector<int> polygon_sizes;   ///< corner count of each polygon
};

/// Reads a mesh, choosing the format by the file's extension (.obj, .off, .ply; any case).
/// @throws std::invalid_argument naming the file and line for an unknown extension, a missing file or
///         a malformed entry (a face index out of range among them).
PolygonMesh read_mesh(const std::string& path);

/// Writes positions (#V x 3) and polygons as a Wavefront OBJ file.
/// @throws std::invalid_argument if the polygons do not fit the positions (as MeshTopology checks) or a
///         coordinate is NaN or infinite; std::runtime_error if the file cannot be written (opening,
///         writing or closing it fails, a full disk included).
void write_obj(const std::string& path, const Eigen::Ref<const Points>& positions,
               const std::vector<int>& corner_vertices, const std::vector<int>& polygon_sizes);

}  // namespace shape_manifold
