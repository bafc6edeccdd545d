#include "shape_manifold/rigid_alignment.h"

#include "core/blended_placement.h"
#include "solvers/frame_solver.h"  // nearest_rotation
#include "shape_manifold/mesh_features.h"

#include <Eigen/Geometry>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace shape_manifold {

namespace {

// Placement weights are empty (all 1) or V finite, non-negative values.
void check_placement_weights(const Eigen::Ref<const Eigen::VectorXd>& weights, int V) {
  if (weights.size() != 0 && (weights.size() != V || !weights.allFinite() || (weights.array() < 0.0).any())) {
    throw std::invalid_argument("placement weights must be " + std::to_string(V) + " finite, non-negative values");
  }
}

}  // namespace

RigidMotion fit_rigid_motion(const Eigen::Ref<const Points>& source, const Eigen::Ref<const Points>& target,
                             const Eigen::Ref<const Eigen::VectorXd>& weights, const std::vector<int>& rows) {
  if (source.rows() != target.rows()) {
    throw std::invalid_argument("fit_rigid_motion: source has " + std::to_string(source.rows()) + " rows, target " +
                                std::to_string(target.rows()));
  }
  if (weights.size() != 0 && weights.size() != source.rows()) {
    throw std::invalid_argument("fit_rigid_motion: weights need one value per row (" + std::to_string(source.rows()) + ")");
  }
  for (int v : rows) {
    if (v < 0 || v >= source.rows()) throw std::invalid_argument("fit_rigid_motion: row index " + std::to_string(v) + " out of range");
  }
  const Eigen::Index count = rows.empty() ? source.rows() : static_cast<Eigen::Index>(rows.size());
  auto index = [&](Eigen::Index i) { return rows.empty() ? i : static_cast<Eigen::Index>(rows[i]); };
  auto weight = [&](Eigen::Index v) { return weights.size() == 0 ? 1.0 : weights[v]; };
  // Only the rows that take part are checked, so that fitting each piece of a mesh stays linear in its size.
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Index v = index(i);
    require_computable_row(source, v, "fit_rigid_motion: source");
    require_computable_row(target, v, "fit_rigid_motion: target");
    if (!std::isfinite(weight(v)) || weight(v) < 0.0) {
      throw std::invalid_argument("fit_rigid_motion: weights must be finite and non-negative");
    }
  }
  double total = 0.0;
  Eigen::Vector3d source_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_mean = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Index v = index(i);
    total += weight(v);
    source_mean += weight(v) * source.row(v).transpose();
    target_mean += weight(v) * target.row(v).transpose();
  }
  RigidMotion motion;
  if (!(total > 0.0)) return motion;
  source_mean /= total;
  target_mean /= total;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Index v = index(i);
    covariance += weight(v) * (target.row(v).transpose() - target_mean) *
                  (source.row(v).transpose() - source_mean).transpose();
  }
  motion.rotation = detail::nearest_rotation(covariance);
  motion.translation = target_mean - motion.rotation * source_mean;
  return motion;
}

void align_pieces(const MeshTopology& topology, Eigen::Ref<Points> positions,
                  const Eigen::Ref<const Points>& reference, const Eigen::Ref<const Eigen::VectorXd>& weights) {
  const int V = topology.vertex_count();
  if (positions.rows() != V || reference.rows() != V) {
    throw std::invalid_argument("align_pieces: positions and reference need " + std::to_string(V) + " rows");
  }
  check_placement_weights(weights, V);
  require_computable(positions, "align_pieces: positions");
  require_computable(reference, "align_pieces: reference");
  std::vector<int> loose;
  const std::vector<std::vector<int>> pieces = piece_vertices(topology, &loose);
  for (int v : loose) positions.row(v) = reference.row(v);
  for (const auto& rows : pieces) {
    const RigidMotion motion = fit_rigid_motion(positions, reference, weights, rows);
    for (int v : rows) {
      positions.row(v) = (motion.rotation * positions.row(v).transpose() + motion.translation).transpose();
    }
  }
}

Eigen::Matrix3d mean_rotation(const std::vector<Eigen::Matrix3d>& rotations, const Eigen::Ref<const Eigen::VectorXd>& weights) {
  if (rotations.empty() || static_cast<Eigen::Index>(rotations.size()) != weights.size()) {
    throw std::invalid_argument("mean_rotation: need as many weights as rotations (at least one), got " +
                                std::to_string(weights.size()) + " weights and " + std::to_string(rotations.size()) +
                                " rotations");
  }
  if (!weights.allFinite() || !(weights.sum() > 0.0)) {
    throw std::invalid_argument("mean_rotation: weights must be finite and sum to a positive value");
  }
  std::vector<int> every(rotations.size());
  std::iota(every.begin(), every.end(), 0);
  return detail::blended_rotation(rotations, detail::weighted_blend(weights, every));
}

void place_on_keyframes(const MeshTopology& topology, Eigen::Ref<Points> positions,
                        const Eigen::Ref<const RowMatrix>& keyframes, const Eigen::Ref<const Eigen::VectorXd>& blend_weights,
                        const Eigen::Ref<const Eigen::VectorXd>& placement_weights) {
  const int V = topology.vertex_count();
  if (positions.rows() != V || keyframes.cols() != 3 * static_cast<Eigen::Index>(V) ||
      blend_weights.size() != keyframes.rows()) {
    throw std::invalid_argument("place_on_keyframes: need " + std::to_string(V) + " positions, keyframes of " +
                                std::to_string(3 * V) + " coordinates and one blend weight per keyframe");
  }
  check_placement_weights(placement_weights, V);
  if (!blend_weights.allFinite() || !(blend_weights.sum() > 0.0)) {
    throw std::invalid_argument("place_on_keyframes: blend weights must be finite and sum to a positive value");
  }
  require_computable(positions, "place_on_keyframes: positions");
  require_computable(keyframes, "place_on_keyframes: keyframes");
  std::vector<int> keys;
  for (Eigen::Index j = 0; j < blend_weights.size(); ++j) {
    if (blend_weights[j] != 0.0) keys.push_back(static_cast<int>(j));
  }
  detail::place_on_blended_keyframes(topology, positions, keyframes, keys, detail::weighted_blend(blend_weights, keys),
                                     placement_weights);
}

double max_distance_after_alignment(const Eigen::Ref<const Points>& a, const Eigen::Ref<const Points>& b) {
  if (a.rows() != b.rows()) throw std::invalid_argument("max_distance_after_alignment: row counts differ");
  require_computable(a, "max_distance_after_alignment: a");
  require_computable(b, "max_distance_after_alignment: b");
  const RigidMotion motion = fit_rigid_motion(a, b, Eigen::VectorXd());
  double worst = 0.0;
  for (Eigen::Index v = 0; v < a.rows(); ++v) {
    worst = std::max(worst, (motion.rotation * a.row(v).transpose() + motion.translation -
                             b.row(v).transpose()).norm());
  }
  return worst;
}

double bounding_box_diagonal(const Eigen::Ref<const Points>& positions) {
  if (positions.rows() == 0) return 0.0;
  require_computable(positions, "bounding_box_diagonal: points");
  return (positions.colwise().maxCoeff() - positions.colwise().minCoeff()).norm();
}

}  // namespace shape_manifold
