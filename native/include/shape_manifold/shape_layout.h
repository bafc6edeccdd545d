#pragma once
/// @file shape_layout.h
/// Dimension reduction of the keyframes (paper section 4.1): each keyframe's feature vector, a point
/// of the 2|E|-dimensional shape space, gets a position in the plane such that similar shapes lie close
/// together. The positions become the vertices of the control mesh (control_mesh.h).

#include "shape_manifold/mesh_features.h"

#include <Eigen/Core>

#include <vector>

namespace shape_manifold {

/// Row-major n x 2 positions in the plane, one keyframe per row.
using Points2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// The dimension reduction the paper compares (section 5.1); it picks LLE.
enum class LayoutMethod {
  LLE,     ///< locally linear embedding (Roweis and Saul 2000), paper eqs (1)-(2)
  Isomap,  ///< geodesic distances in the neighbour graph, then classical MDS (Tenenbaum et al. 2000)
  LTSA,    ///< local tangent space alignment (Zhang and Zha 2002)
  /// keyframes in a visiting order (LayoutOptions::order) at equal steps round a circle, or along three
  /// quarters of it when the order is open: a sequence through them runs along the domain's rim in order
  Sequence,
};

/// Settings of compute_layout().
struct LayoutOptions {
  /// Which embedding; the paper (section 4.1) picks LLE.
  LayoutMethod method = LayoutMethod::LLE;
  /// Neighbours k of each keyframe; 0 means ceil(n / 2) (paper section 5.2). Clamped to [2, n - 1]
  /// ([3, n - 1] for LTSA, whose 2D tangent fit of fewer than 4 points leaves no residual to align).
  /// If the symmetric k-nearest-neighbour graph is disconnected, k grows until it is connected (a
  /// disconnected graph leaves the relative placement of its parts undetermined, for every method).
  int neighbours = 0;
  /// LLE: added to the diagonal of each local Gram matrix as this fraction of its trace, so that the
  /// weights stay unique when k exceeds the dimension the neighbours span.
  double regularization = 1e-3;
  /// Sequence: the visiting order, every keyframe index exactly once (empty: 0, 1, .., n - 1).
  std::vector<int> order;
  /// Sequence: the order closes into a cycle (a full circle) rather than an open arc.
  bool closed = false;
};

/// Positions in the plane of n keyframes, rows of `features` (n x d, e.g. from pose_features()).
///
/// The neighbours of a keyframe are its k nearest by Euclidean distance in feature space (ties go to
/// the lower index). With n = 3 every method reduces to classical MDS of the features, which then
/// keeps the three distances exactly: LLE's and LTSA's normalised embeddings of three points are an
/// equilateral triangle whatever the keyframes, and Isomap's neighbour graph is complete.
///
/// The result is normalised, deterministically (same input, bit-identical output): centred on the
/// origin; rotated so that the principal axis of the points is x (where they have none, their two
/// variances agreeing within 1e-8 as in the whitened output of LLE and LTSA always, so that the
/// lowest-index point away from the origin, normally keyframe 0, lies on the x axis); scaled to a
/// root-mean-square distance of 1 from the origin;
/// reflected so that keyframe 0 has x <= 0 and the lowest-index point with |y| > 1e-9 has y > 0. So it
/// is invariant under rotation, translation and uniform scaling of the feature space.
///
/// Keyframes whose feature vectors lie on a line (the smaller eigenvalue of the 2x2 covariance of their
/// PCA below 1e-10 of the larger) are refused for every method: a control mesh over them would have
/// only degenerate triangles in shape space. When the method's embedding collapses (its points lie on
/// a line by the same test, or two of them coincide within 1e-9 of the RMS radius), the layout falls
/// back to classical MDS (PCA) of the feature vectors themselves.
/// The Sequence method uses no distances: it puts keyframe order[i] at angle 2 pi i / n (closed) or
/// 3 pi i / (2 (n - 1)) (open) on the unit circle, centred as above.
/// @throws std::invalid_argument if n < 3; a feature is NaN or infinite; two keyframes are equal
///         within 1e-12 of the largest feature vector norm (the message names both); options has
///         neighbours < 0, a negative or non-finite regularization, an unknown method, or (Sequence) an
///         order that does not list every keyframe exactly once; the keyframes
///         lie on a line in shape space; or the fallback puts two keyframes at one point (they differ
///         only in directions no 2D layout keeps; the message names both). The last two ask for the 2D
///         positions to be given explicitly.
/// @throws std::runtime_error if an eigen-decomposition or a local LLE solve fails.
Points2 compute_layout(const Eigen::Ref<const RowMatrix>& features, const LayoutOptions& options = {});

}  // namespace shape_manifold
