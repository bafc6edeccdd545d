#pragma once
/// @file mesh_topology.h
/// Connectivity shared by every pose of a mesh: the triangulation of its polygons, its edges, their
/// incident faces, a consistent orientation and its connected pieces. Everything here depends on the
/// face list only, never on vertex positions.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace shape_manifold {

/// Row-major #V x 3 positions, the memory layout of numpy and Blender arrays.
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Row-major #F x 3 vertex indices of triangles.
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Row-major #E x 2 vertex indices of edges.
using EdgeList = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// How an edge takes part in bending.
enum class EdgeKind : std::uint8_t {
  Interior,     ///< two consistently oriented triangles: has a length and a dihedral angle
  Boundary,     ///< one triangle: length only
  NonManifold,  ///< three or more triangles: length only, no bending term across it
  Seam,         ///< two triangles whose orientations cannot agree (non-orientable piece): length only
};

/// What the topology found in the input, for the caller to show or log.
struct TopologyReport {
  int vertex_count = 0;              ///< #V, including vertices on no face
  int polygon_count = 0;             ///< polygons given
  int triangle_count = 0;            ///< triangles after triangulating the polygons
  int edge_count = 0;                ///< #E of the triangulation
  int boundary_edge_count = 0;       ///< edges with one triangle
  int non_manifold_edge_count = 0;   ///< edges with three or more triangles (no bending term)
  int seam_edge_count = 0;           ///< edges where a non-orientable piece closes (no bending term)
  int reoriented_triangle_count = 0; ///< triangles flipped to agree with their neighbours
  int loose_vertex_count = 0;        ///< vertices on no face (they follow the caller's reference)
  int piece_count = 0;               ///< connected pieces (vertices sharing triangles)
};

/// Triangulated, consistently oriented connectivity of a polygon mesh.
///
/// Polygons are fan-triangulated from their first corner, without new vertices, so every pose of the
/// mesh is triangulated the same way. Triangles are flipped where needed so that neighbours agree
/// (breadth-first from the lowest-numbered triangle of each piece, which keeps its input orientation).
/// Edges are numbered in increasing order of (min vertex, max vertex); each edge's direction
/// (edges()(e, 0) -> edges()(e, 1)) is the one its first triangle traverses.
class MeshTopology {
 public:
  /// Builds from Blender's polygon layout: `corner_vertices` holds every polygon's corner vertex indices
  /// one polygon after another, `polygon_sizes` one corner count per polygon.
  /// @throws std::invalid_argument on a vertex count < 1, a polygon with fewer than 3 corners, sizes that
  ///         do not add up to the corner count, an index outside [0, vertex_count), or a polygon that uses
  ///         one vertex twice.
  static MeshTopology from_polygons(int vertex_count, const std::vector<int>& corner_vertices,
                                    const std::vector<int>& polygon_sizes);

  /// Builds from a #F x 3 triangle array. Same failures as from_polygons().
  static MeshTopology from_triangles(int vertex_count, const Eigen::Ref<const Triangles>& triangles);

  /// Number of vertices #V (including loose ones).
  int vertex_count() const { return vertex_count_; }
  /// Number of triangles #T.
  int triangle_count() const { return static_cast<int>(triangles_.rows()); }
  /// Number of edges #E.
  int edge_count() const { return static_cast<int>(edges_.rows()); }

  /// #T x 3 consistently oriented triangles.
  const Triangles& triangles() const { return triangles_; }
  /// #T polygon index each triangle came from.
  const std::vector<int>& triangle_polygon() const { return triangle_polygon_; }
  /// #E x 2 edge endpoints, directed as the edge's first triangle traverses it.
  const EdgeList& edges() const { return edges_; }
  /// #E kind of each edge.
  const std::vector<EdgeKind>& edge_kinds() const { return edge_kinds_; }
  /// #T x 3 edge index of each triangle side; side k joins corners k and (k + 1) % 3.
  const Triangles& triangle_edges() const { return triangle_edges_; }
  /// #E x 2 triangles of an interior edge: column 0 traverses the edge forwards, column 1 backwards.
  /// Boundary, seam and non-manifold edges hold their first triangle in column 0 and -1 in column 1.
  const EdgeList& edge_triangles() const { return edge_triangles_; }
  /// #V piece index of each vertex, -1 for a loose vertex; pieces are numbered 0 .. piece_count - 1.
  const std::vector<int>& vertex_piece() const { return vertex_piece_; }
  /// Indices of the edges of kind Interior, in increasing order.
  const std::vector<int>& interior_edges() const { return interior_edges_; }
  /// Counts of what was found.
  const TopologyReport& report() const { return report_; }

 private:
  MeshTopology() = default;
  void build(int vertex_count, std::vector<int> triangle_vertices, std::vector<int> triangle_polygon,
             int polygon_count);
  void build_edges();
  void orient_triangles();
  void classify_edges();
  void find_pieces();

  int vertex_count_ = 0;
  Triangles triangles_;
  std::vector<int> triangle_polygon_;
  EdgeList edges_;
  std::vector<EdgeKind> edge_kinds_;
  Triangles triangle_edges_;
  EdgeList edge_triangles_;
  std::vector<int> vertex_piece_;
  std::vector<int> interior_edges_;
  // Triangles around each edge (CSR): edge_face_offsets_[e] .. edge_face_offsets_[e + 1].
  std::vector<int> edge_face_offsets_;
  std::vector<int> edge_faces_;
  TopologyReport report_;
};

/// The vertices of each connected piece (piece_count() lists, in increasing order) and, in `loose` if
/// given, the vertices on no face.
std::vector<std::vector<int>> piece_vertices(const MeshTopology& topology, std::vector<int>* loose = nullptr);

}  // namespace shape_manifold
