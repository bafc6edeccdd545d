#include "shape_manifold/rigid_alignment.h"

#include "shape_manifold/mesh_features.h"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <stdexcept>
#include <string>

namespace shape_manifold {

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
  if (!source.allFinite() || !target.allFinite()) {
    throw std::invalid_argument("fit_rigid_motion: source or target holds a NaN or infinite coordinate");
  }
  if (!weights.allFinite() || (weights.array() < 0.0).any()) {
    throw std::invalid_argument("fit_rigid_motion: weights must be finite and non-negative");
  }
  const Eigen::Index count = rows.empty() ? source.rows() : static_cast<Eigen::Index>(rows.size());
  auto index = [&](Eigen::Index i) { return rows.empty() ? i : static_cast<Eigen::Index>(rows[i]); };
  auto weight = [&](Eigen::Index v) { return weights.size() == 0 ? 1.0 : weights[v]; };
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
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d signs(1.0, 1.0, (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0);
  motion.rotation = svd.matrixU() * signs.asDiagonal() * svd.matrixV().transpose();
  motion.translation = target_mean - motion.rotation * source_mean;
  return motion;
}

void align_pieces(const MeshTopology& topology, Eigen::Ref<Points> positions,
                  const Eigen::Ref<const Points>& reference, const Eigen::Ref<const Eigen::VectorXd>& weights) {
  const int V = topology.vertex_count();
  if (positions.rows() != V || reference.rows() != V) {
    throw std::invalid_argument("align_pieces: positions and reference need " + std::to_string(V) + " rows");
  }
  if (weights.size() != 0 && (weights.size() != V || !weights.allFinite() || (weights.array() < 0.0).any())) {
    throw std::invalid_argument("placement weights must be " + std::to_string(V) + " finite, non-negative values");
  }
  if (!positions.allFinite() || !reference.allFinite()) {
    throw std::invalid_argument("align_pieces: positions or reference hold a NaN or infinite coordinate");
  }
  std::vector<std::vector<int>> pieces(topology.report().piece_count);
  for (int v = 0; v < V; ++v) {
    const int piece = topology.vertex_piece()[v];
    if (piece < 0) {
      positions.row(v) = reference.row(v);
    } else {
      pieces[piece].push_back(v);
    }
  }
  for (const auto& rows : pieces) {
    const RigidMotion motion = fit_rigid_motion(positions, reference, weights, rows);
    for (int v : rows) {
      positions.row(v) = (motion.rotation * positions.row(v).transpose() + motion.translation).transpose();
    }
  }
}

double max_distance_after_alignment(const Eigen::Ref<const Points>& a, const Eigen::Ref<const Points>& b) {
  if (a.rows() != b.rows()) throw std::invalid_argument("max_distance_after_alignment: row counts differ");
  if (!a.allFinite() || !b.allFinite()) throw std::invalid_argument("max_distance_after_alignment: NaN or infinite coordinate");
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
