#pragma once
/// @file mesh_io.h
/// Reading and writing keyframe files: Wavefront OBJ, OFF and PLY (ASCII or binary, either byte order).
/// Only positions and polygons are read; vertex order and polygon order are kept exactly. A file is read
/// whole or refused: nothing is guessed (no zero for a missing coordinate, no half-read binary body).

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
/// OBJ corners are 1-based, negative ones relative to the last vertex read; OFF and PLY ones 0-based.
/// OFF variants whose vertex lines carry more than the coordinates (COFF, NOFF, STOFF and their mixes,
/// as MeshLab writes them) are read as OFF, the extra numbers skipped. A PLY vertex element must have x,
/// y and z properties (others are skipped); a PLY face takes its
/// corners from the `vertex_indices` (or `vertex_index`) list only.
/// @throws std::invalid_argument naming the file and the line (OBJ, OFF) or element (PLY, as "vertex 4"
///         or "face 2") for an unknown extension, a missing file, a malformed or truncated entry, a NaN or
///         infinite coordinate, a face of fewer than 3 corners, an OBJ corner 0 or a corner index
///         outside the vertices, a PLY without x, y or z or without a vertex index list, an OFF of other than
///         3D points (4OFF, nOFF) or a binary OFF, or no vertices.
PolygonMesh read_mesh(const std::string& path);

/// Writes positions (#V x 3) and polygons as a Wavefront OBJ file.
/// @throws std::invalid_argument if the polygons do not fit the positions (as MeshTopology checks) or a
///         coordinate is NaN or infinite; std::runtime_error if the file cannot be written (opening,
///         writing or closing it fails, a full disk included).
void write_obj(const std::string& path, const Eigen::Ref<const Points>& positions,
               const std::vector<int>& corner_vertices, const std::vector<int>& polygon_sizes);

}  // namespace shape_manifold
