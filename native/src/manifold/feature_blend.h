#pragma once
// Blends of keyframe features with signed weights whose lengths every triangle can take. Internal to
// the manifold.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <vector>

namespace shape_manifold::detail {

// sum_j c_j F_j over n keyframe feature rows F (n x 2#E: angles, then lengths) for weights c summing
// to 1, with the lengths of each triangle kept inside the triangle inequalities. A convex blend
// (c >= 0) always satisfies them and is returned as it is. Negative weights (an interpolating
// surface or sequence overshooting next to a keyframe) extrapolate, and a triangle that is thin in the
// keys can flip: its lengths break an inequality, which no triangle can have. There each edge keeps a
// share k_e in [0, 1] of the change from the convex blend of the keys of positive weight (c+ / sum c+)
// to the linear blend, its angle by the same share. The shares minimise sum_e q_e (1 - k_e)^2 (q_e:
// the squared change of its length plus that of its angle times its length, so that the edges the blend
// moves least give way first, and an angle that turns far is not pulled for a small length) plus a barrier that
// keeps every tangent length (semi-perimeter minus a side) above half of the convex blend's and is 0
// above three quarters of it: a strictly convex problem, so the shares are unique and move
// continuously with c, and the blend is linear wherever every triangle keeps three quarters.
class FeatureBlend {
 public:
  // features: n x 2#E keyframe features of `topology` (pose_features()), kept by reference (the owner's
  // copy, which must outlive the blend).
  FeatureBlend(const MeshTopology& topology, const RowMatrix& features);

  // 2#E features of n weights (the caller checks their size and finiteness).
  Eigen::VectorXd blend(const Eigen::Ref<const Eigen::VectorXd>& weights) const;
  // `linear` (2#E features that these weights stand for, such as a KeyframeSequence's blend of the
  // features, which leans on the same keys) with the lengths of each triangle kept inside its
  // inequalities as blend() keeps sum_j c_j F_j: pulled towards the convex blend of the keys of positive
  // weight; returned as it is when no weight is negative.
  Eigen::VectorXd blend_towards(const Eigen::Ref<const Eigen::VectorXd>& weights, Eigen::VectorXd linear) const;
  // m x 2#E features, row f of m x n weights row f.
  RowMatrix blend_rows(const Eigen::Ref<const RowMatrix>& weights) const;

 private:
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> triangle_edges_;  // #T x 3
  std::vector<int> edge_triangle_start_, edge_triangle_list_;            // triangles of edge e: CSR
  const RowMatrix& features_;
};

}  // namespace shape_manifold::detail
