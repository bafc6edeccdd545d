#pragma once
// Placing each piece of a reconstruction where blended keyframes put it, for any blend of the keys'
// values: the weights of a domain point (a weighted mean), or a keyframe sequence's blend, which keeps
// still what two consecutive keys agree on (KeyframeSequence::blend). The rigid fits of a piece onto
// each keyframe are blended as values: the centroid it goes to, and its rotation on the rotation group.
// Internal to the core and the manifold.

#include "shape_manifold/mesh_features.h"  // RowMatrix
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <functional>
#include <vector>

namespace shape_manifold::detail {

// Blends values of the keyframes it reads (its `keys`, a list the caller keeps beside it): row i of
// `values` (k x m) belongs to keyframe keys[i], and each `group` consecutive columns are one point (a
// position: 3) whose change is measured as one distance. Returns the m blended values.
using KeyBlend = std::function<Eigen::VectorXd(const RowMatrix& values, int group)>;

// The blend sum_i c_{keys[i]} v_i / sum_i c_{keys[i]} of n weights c over the keyframes `keys` (their
// sum positive), which ignores grouping.
KeyBlend weighted_blend(const Eigen::Ref<const Eigen::VectorXd>& weights, const std::vector<int>& keys);

// The rotation vector (axis times angle in [0, pi]; at pi either axis) of a rotation, and back.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d rotation_exp(const Eigen::Vector3d& turn);

// The blend of rotations R_i (one per key the blend reads) on the rotation group: the R with
// blend_i(log(R^T R_i)) = 0, by fixed-point steps R <- R exp(blend_i(log(R^T R_i))) from the rotation
// nearest to blend_i(R_i). With weighted_blend() it is the weighted Karcher mean (mean_rotation()).
Eigen::Matrix3d blended_rotation(const std::vector<Eigen::Matrix3d>& rotations, const KeyBlend& blend);

// place_on_keyframes() with the keys' values blended by `blend`, which reads the keyframes `keys` (rows of
// `keyframes`); only those are fitted. Sizes are the caller's to check.
void place_on_blended_keyframes(const MeshTopology& topology, Eigen::Ref<Points> positions,
                                const Eigen::Ref<const RowMatrix>& keyframes, const std::vector<int>& keys,
                                const KeyBlend& blend, const Eigen::Ref<const Eigen::VectorXd>& placement_weights);

}  // namespace shape_manifold::detail
