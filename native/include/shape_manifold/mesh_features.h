#pragma once
/// @file mesh_features.h
/// Shape features of a pose (paper section 3): the dihedral angle and the length of every edge,
/// stacked as Phi = (Theta, L), a point of the 2|E|-dimensional shape space.

#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <vector>

namespace shape_manifold {

/// Row-major matrix, one pose or one feature vector per row (numpy's (n, ...) layout).
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Signed dihedral angle (radians, in (-pi, pi]) between the triangles of an interior edge: the angle
/// that turns the normal of edge_triangles(e, 0) into the normal of edge_triangles(e, 1) about the
/// edge direction. 0 means flat; convex folds (outward normals) are positive. Degenerate triangles
/// give 0. Boundary, seam and non-manifold edges have no angle and return 0.
/// @param positions #V x 3 vertex positions.
/// @throws std::invalid_argument for an edge index outside [0, #E), positions of the wrong size, or a
///         NaN, infinite or too large coordinate (see require_computable()) at the edge's four vertices.
double dihedral_angle(const MeshTopology& topology, const Eigen::Ref<const Points>& positions, int edge);

/// Mean length of the topology's edges in `positions` (#V x 3, unchecked), 0 for a mesh without edges.
double mean_edge_length(const MeshTopology& topology, const Eigen::Ref<const Points>& positions);

/// Feature vector of one pose: a 2|E| vector, angles (radians) of edges 0..#E-1 first, then their
/// lengths (the units of the positions). Edges without an angle hold 0 there.
/// @param positions #V x 3 vertex positions.
/// @throws std::invalid_argument if positions has other than topology.vertex_count() rows or holds a
///         NaN, infinite or too large coordinate (see require_computable(); the message names the row).
Eigen::VectorXd mesh_features(const MeshTopology& topology, const Eigen::Ref<const Points>& positions);

/// Feature vectors of a stack of poses, n x 2|E|, with each edge's angle unwrapped across the poses by
/// unwrap_angles_consistently(), neighbours being the other edges of an edge's triangles: the n values
/// are shifted by multiples of 2 pi onto an arc of the circle that holds them all, so that no blend of
/// them jumps by 2 pi (an angle near +-pi in one pose and its wrapped twin in another stay neighbours),
/// where a fold passes through +-pi the edges along it turn the same way, and a crease that folds one
/// way in some poses and the other way in others opens through flat as its surroundings do. Then an edge
/// whose angles pass +-pi in some poses takes the arc that does not (its values in [-pi, pi]) where that
/// makes every pose walk the rings of triangles round both its ends the same way: rebuilt from lengths and
/// angles alone, a vertex's ring closes with a turn of 0 or of a full 2 pi in the unit quaternions, and a
/// blend of two poses that close it differently passes a half turn there, where no ring exists.
/// @param poses n x 3#V, row j the #V x 3 positions of pose j flattened row-major.
/// @throws std::invalid_argument if n < 1, the width is not 3 * vertex_count(), or a coordinate is
///         NaN, infinite or too large (see require_computable(); the message names the pose).
RowMatrix pose_features(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& poses);

/// Unwraps each column of `angles` (n x m, radians) in place onto the shortest arc holding its values;
/// the arc is then shifted by 2 pi k so that its middle lies in (-pi, pi].
void unwrap_angles_across_rows(Eigen::Ref<RowMatrix> angles);

/// Radians by which an arc holding a column's values may be longer than a half turn and still be chosen
/// by unwrap_angles_consistently(). Two such arcs hold the values only when these sit in two clusters
/// about pi apart: the angle changes by about pi between poses, and the shortest way round is a coin toss.
inline constexpr double kUnwrappingTolerance = 0.5;

/// Unwraps each column of `angles` (n x m, radians) in place as unwrap_angles_across_rows() does, except
/// where another arc no longer than pi + `tolerance`, or the arc that does not pass +-pi (from the least
/// of the values taken in [-pi, pi] to the greatest), holds the values too: such a column takes the arc,
/// among those, along which its values change across the rows most like its neighbours' values do
/// (least sum of squared differences of the values less their column means). Columns are chosen in
/// waves outward from those with a single arc (each against its neighbours chosen before it), then edge
/// by edge against all neighbours until no choice changes. That keeps the edges of a fold that passes
/// through +-pi turning one way instead of half of them each way, and lets the edges of a crease that
/// folds both ways over the rows open through flat where their neighbours do, rather than through +-pi
/// (where two triangles lie on each other) because that way is shorter. Every value stays its input plus a
/// multiple of 2 pi; each arc's middle lies in (-pi, pi].
void unwrap_angles_consistently(Eigen::Ref<RowMatrix> angles, const std::vector<std::vector<int>>& neighbours,
                                double tolerance = kUnwrappingTolerance);

/// Throws std::invalid_argument naming `what` if `values` holds a NaN or an infinite entry.
void require_finite(const Eigen::Ref<const RowMatrix>& values, const char* what);

/// Largest coordinate magnitude of a pose or a domain point the library computes with: far beyond any
/// real shape in any unit, below 3.4e38 (float32's largest value, which Blender stores for an overflowed
/// coordinate), and small enough that the reconstruction's energies (fourth powers of lengths) and the
/// products of their derivatives stay finite.
inline constexpr double kLargestCoordinate = 1e30;

/// Throws std::invalid_argument naming `what` and the row if `values` holds a NaN or an infinite entry
/// or one whose magnitude exceeds kLargestCoordinate.
void require_computable(const Eigen::Ref<const RowMatrix>& values, const char* what);

/// require_computable() for one row of `values` (the message names it): for callers that read only some
/// rows, so that checking stays proportional to what they read. @pre 0 <= row < values.rows().
void require_computable_row(const Eigen::Ref<const RowMatrix>& values, Eigen::Index row, const char* what);

}  // namespace shape_manifold
