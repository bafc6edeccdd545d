#pragma once
// Placing each piece of a reconstruction where blended keyframes put it, for any blend of the keys'
// values: the weights of a domain point (a weighted mean), or a keyframe sequence's blend, which keeps
// still what two consecutive keys agree on (KeyframeSequence::blend). The rigid fits of a piece onto
// each keyframe are blended as values: the centroid it goes to, and its rotation on the rotation group.

#include "shape_manifold/mesh_features.h"  // RowMatrix
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <functional>
#include <vector>

namespace shape_manifold::detail {

// Blends per-key values: row j of `values` (n x m) belongs to keyframe j, and each `group` consecutive
// columns are one point (a position: 3) whose change is measured as one distance. Returns the m values.
using KeyBlend = std::function<Eigen::VectorXd(const RowMatrix& values, int group)>;

// The blend sum_j c_j v_j / sum_j c_j of n weights c (sum positive), which ignores grouping.
KeyBlend weighted_blend(const Eigen::Ref<const Eigen::VectorXd>& weights);

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d rotation_exp(const Eigen::Vector3d& turn);

// The blend of n rotations on the rotation group: the R with blend_j(log(R^T R_j)) = 0, by fixed-point
// steps R <- R exp(blend_j(log(R^T R_j))) from the rotation nearest to blend_j(R_j). With
// weighted_blend() it is the weighted Karcher mean (mean_rotation()).
Eigen::Matrix3d blended_rotation(const std::vector<Eigen::Matrix3d>& rotations, const KeyBlend& blend);

// place_on_keyframes() with the keys' values blended by `blend`; `keys` lists the keyframes the blend
// reads (the others' rows are left 0). Sizes are the caller's to check.
void place_on_blended_keyframes(const MeshTopology& topology, Eigen::Ref<Points> positions,
                                const Eigen::Ref<const RowMatrix>& keyframes, const std::vector<int>& keys,
                                const KeyBlend& blend, const Eigen::Ref<const Eigen::VectorXd>& placement_weights);

}  // namespace shape_manifold::detail
