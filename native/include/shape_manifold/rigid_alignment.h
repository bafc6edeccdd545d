#pragma once
/// @file rigid_alignment.h
/// Weighted rigid fits (Kabsch) that place a reconstructed frame onto a reference, one connected piece
/// at a time, so that a sequence neither jumps nor drifts.

#include "shape_manifold/mesh_features.h"  // RowMatrix
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <vector>

namespace shape_manifold {

/// Proper rigid motion x -> rotation * x + translation.
struct RigidMotion {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< 3 x 3, orthonormal, determinant +1
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   ///< 3, units of the positions
};

/// The proper rigid motion minimising sum_i w_i |R source_i + t - target_i|^2 over the listed rows.
/// A degenerate target (all points on a line or one point) still returns a proper rotation; zero total
/// weight returns the identity.
/// @param source, target #V x 3 positions; @param weights #V non-negative weights, or empty for all 1;
/// @param rows the row indices that take part (all rows when empty).
/// @throws std::invalid_argument on mismatched row counts, a weight vector of the wrong size, a row index
///         out of range, or, in a row that takes part, a negative or non-finite weight or a NaN, infinite
///         or too large coordinate (see require_computable()). Rows that do not take part are not read.
RigidMotion fit_rigid_motion(const Eigen::Ref<const Points>& source, const Eigen::Ref<const Points>& target,
                             const Eigen::Ref<const Eigen::VectorXd>& weights,
                             const std::vector<int>& rows = {});

/// Moves each connected piece of `positions` (#V x 3) by its own rigid fit onto `reference` (#V x 3);
/// loose vertices (on no face) take the reference position. @param weights #V or empty (all 1).
/// @throws std::invalid_argument on mismatched row counts, negative or non-finite weights, or a NaN,
///         infinite or too large coordinate (see require_computable()).
void align_pieces(const MeshTopology& topology, Eigen::Ref<Points> positions,
                  const Eigen::Ref<const Points>& reference, const Eigen::Ref<const Eigen::VectorXd>& weights);

/// The weighted mean of rotations on the rotation group (Karcher mean): the R with
/// sum_j w_j log(R^T R_j) = 0, by fixed-point steps R <- R exp(sum_j w_j log(R^T R_j)) from the rotation
/// nearest to sum_j w_j R_j. Weights may be negative (the affine weights of a spline), and are
/// normalised by their sum. Two rotations blend along the shortest great arc at constant speed.
/// @param rotations 3 x 3 rotations, as many as weights.
/// @throws std::invalid_argument on mismatched counts, none at all, a non-finite weight or weights that
///         do not sum to a positive value.
Eigen::Matrix3d mean_rotation(const std::vector<Eigen::Matrix3d>& rotations, const Eigen::Ref<const Eigen::VectorXd>& weights);

/// Places each connected piece of `positions` (#V x 3) where keyframes blended by `blend_weights` put it:
/// the piece turns by the mean_rotation() of its rigid fits onto each keyframe of non-zero weight c_j
/// (weighted by c_j), and its centroid goes to sum_j c_j (the piece's centroid in keyframe j), both
/// under the per-vertex `placement_weights`. Unlike a fit onto the vertex blend sum_j c_j X_j, which
/// shrinks between keys that turn far apart and so turns fastest halfway, this turns evenly between
/// keys, and is the fit onto keyframe j at c = e_j. Loose vertices take sum_j c_j X_j; a piece of zero
/// placement weight stays where it is.
/// @param keyframes n x 3#V, row j keyframe j's #V x 3 positions flattened; @param blend_weights n values;
/// @param placement_weights #V non-negative values or empty (all 1).
/// @throws std::invalid_argument on mismatched sizes, non-finite or too large values (see
///         require_computable()), negative placement weights or blend weights that do not sum to a
///         positive value.
void place_on_keyframes(const MeshTopology& topology, Eigen::Ref<Points> positions,
                        const Eigen::Ref<const RowMatrix>& keyframes, const Eigen::Ref<const Eigen::VectorXd>& blend_weights,
                        const Eigen::Ref<const Eigen::VectorXd>& placement_weights);

/// Largest vertex distance between `a` and `b` (#V x 3 each) after the best rigid fit of a onto b:
/// the error measure of a reconstruction. @throws std::invalid_argument on mismatched row counts or
/// a NaN, infinite or too large coordinate (see require_computable()).
double max_distance_after_alignment(const Eigen::Ref<const Points>& a, const Eigen::Ref<const Points>& b);

/// Length of the diagonal of the axis-aligned bounding box of #V x 3 positions (0 for none).
/// @throws std::invalid_argument on a NaN, infinite or too large coordinate (see require_computable();
///         the message names the row).
double bounding_box_diagonal(const Eigen::Ref<const Points>& positions);

}  // namespace shape_manifold
