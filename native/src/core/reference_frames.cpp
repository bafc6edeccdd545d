#include "core/reference_frames.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace shape_manifold::detail {
namespace {

// Mean over edges of positive target length of |reference length - target| / target.
double mean_length_error(const MeshTopology& topology, const Eigen::Ref<const Points>& reference,
                         const Eigen::Ref<const Eigen::VectorXd>& lengths) {
  const auto& edges = topology.edges();
  double sum = 0.0;
  int counted = 0;
  for (int e = 0; e < topology.edge_count(); ++e) {
    const double target = lengths[e];
    if (!(target > 0.0)) continue;
    sum += std::abs((reference.row(edges(e, 1)) - reference.row(edges(e, 0))).norm() - target) / target;
    ++counted;
  }
  return counted ? sum / counted : 0.0;
}

}  // namespace

ReferenceFrames reference_frames(const MeshTopology& topology, const LocalTriangles& local,
                                 const Eigen::Ref<const Points>& reference, const Eigen::Ref<const Eigen::VectorXd>& lengths,
                                 const Eigen::VectorXd& placement_weights) {
  const auto& triangles = topology.triangles();
  const int T = topology.triangle_count();
  ReferenceFrames result;
  result.maps.resize(T);
  result.trust.resize(T);
  const double misfit = mean_length_error(topology, reference, lengths) / kFitLength;
  const double fitness = 1.0 / (1.0 + std::pow(misfit, 8));
  const double heaviest = placement_weights.size() ? placement_weights.maxCoeff() : 1.0;
  for (int t = 0; t < T; ++t) {
    Eigen::Matrix<double, 3, 2> local_corners;
    Eigen::Matrix3d reference_corners;
    for (int k = 0; k < 3; ++k) {
      local_corners.row(k) << local.corners(t, 2 * k), local.corners(t, 2 * k + 1);
      reference_corners.row(k) = reference.row(triangles(t, k));
    }
    const Eigen::Matrix<double, 3, 2> p = local_corners.rowwise() - local_corners.colwise().mean();
    const Eigen::Matrix3d q = reference_corners.rowwise() - reference_corners.colwise().mean();
    // Least squares q_k = M p_k over the corners (p spans the plane: local triangles are never flat).
    const Eigen::Matrix<double, 3, 2> m = q.transpose() * p * (p.transpose() * p).inverse();
    const double size = std::sqrt(0.5 * m.squaredNorm());  // 1 for a rotation's first two columns
    Eigen::Matrix3d map = Eigen::Matrix3d::Zero();
    if (size > 0.0) {
      map.leftCols<2>() = m / size;
      map.col(2) = map.col(0).cross(map.col(1));
    }
    result.maps[t] = map;
    double weight = 1.0;
    if (placement_weights.size()) {
      for (int k = 0; k < 3; ++k) weight = std::min(weight, heaviest > 0.0 ? placement_weights[triangles(t, k)] / heaviest : 0.0);
    }
    result.trust[t] = weight * std::min(1.0, size * size) * fitness;
  }
  return result;
}

}  // namespace shape_manifold::detail
