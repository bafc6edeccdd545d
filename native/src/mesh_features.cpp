#include "shape_manifold/mesh_features.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace shape_manifold {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

Eigen::Vector3d row(const Eigen::Ref<const Points>& positions, int v) { return positions.row(v).transpose(); }

// A power of two that brings `largest` (> 0) to [1, 2): multiplying by it is exact, so products of
// values scaled by it neither overflow nor underflow and elsewhere give the same bits as unscaled.
// Clamped so that the factor itself stays finite for subnormal values.
double unit_scale(double largest) { return std::ldexp(1.0, std::min(-std::ilogb(largest), 1000)); }

// |d|, without the underflow of squaring tiny coordinates.
double edge_length(const Eigen::Vector3d& d) {
  const double largest = d.cwiseAbs().maxCoeff();
  if (largest == 0.0) return 0.0;
  const double scale = unit_scale(largest);
  return (d * scale).norm() / scale;
}

// Two sides of triangle t from its first corner.
Eigen::Matrix<double, 3, 2> triangle_sides(const Eigen::Ref<const Points>& positions, const Triangles& triangles, int t) {
  const Eigen::Vector3d a = row(positions, triangles(t, 0));
  Eigen::Matrix<double, 3, 2> sides;
  sides << row(positions, triangles(t, 1)) - a, row(positions, triangles(t, 2)) - a;
  return sides;
}

// The signed angle of interior edge `edge` (see dihedral_angle()); positions are checked by the caller.
// The sides are scaled by unit_scale() of the largest coordinate difference.
double interior_dihedral(const MeshTopology& topology, const Eigen::Ref<const Points>& positions, int edge) {
  const auto& edges = topology.edges();
  Eigen::Matrix<double, 3, 2> sides1 = triangle_sides(positions, topology.triangles(), topology.edge_triangles()(edge, 0));
  Eigen::Matrix<double, 3, 2> sides2 = triangle_sides(positions, topology.triangles(), topology.edge_triangles()(edge, 1));
  Eigen::Vector3d direction = row(positions, edges(edge, 1)) - row(positions, edges(edge, 0));
  const double largest = std::max({sides1.cwiseAbs().maxCoeff(), sides2.cwiseAbs().maxCoeff(), direction.cwiseAbs().maxCoeff()});
  if (largest == 0.0) return 0.0;
  const double scale = unit_scale(largest);
  sides1 *= scale;
  sides2 *= scale;
  direction *= scale;
  const Eigen::Vector3d n1 = sides1.col(0).cross(sides1.col(1)), n2 = sides2.col(0).cross(sides2.col(1));
  const double length = direction.norm();
  if (length == 0.0) return 0.0;
  // theta = atan2(e . (n1 x n2), n1 . n2) (paper section 3); unnormalised normals scale both alike.
  return std::atan2(direction.dot(n1.cross(n2)) / length, n1.dot(n2));
}

void check_positions(const MeshTopology& topology, const Eigen::Ref<const Points>& positions) {
  if (positions.rows() != topology.vertex_count()) {
    throw std::invalid_argument("positions have " + std::to_string(positions.rows()) +
                                " rows but the mesh has " + std::to_string(topology.vertex_count()) +
                                " vertices");
  }
  require_computable(positions, "positions");
}

}  // namespace

void require_finite(const Eigen::Ref<const RowMatrix>& values, const char* what) {
  if (!values.allFinite()) {
    for (Eigen::Index i = 0; i < values.rows(); ++i) {
      if (!values.row(i).allFinite()) {
        throw std::invalid_argument(std::string(what) + " row " + std::to_string(i) +
                                    " holds a NaN or infinite value");
      }
    }
  }
}

void require_computable(const Eigen::Ref<const RowMatrix>& values, const char* what) {
  require_finite(values, what);
  for (Eigen::Index i = 0; i < values.rows(); ++i) {
    Eigen::Index column = 0;
    const double largest = values.row(i).size() == 0 ? 0.0 : values.row(i).cwiseAbs().maxCoeff(&column);
    if (largest > kLargestCoordinate) {
      std::ostringstream message;
      message << what << " row " << i << " holds " << values(i, column)
              << ", too large to compute with (magnitude above " << kLargestCoordinate << ")";
      throw std::invalid_argument(message.str());
    }
  }
}

double dihedral_angle(const MeshTopology& topology, const Eigen::Ref<const Points>& positions, int edge) {
  if (edge < 0 || edge >= topology.edge_count()) {
    throw std::invalid_argument("edge " + std::to_string(edge) + " is outside [0, " + std::to_string(topology.edge_count()) + ")");
  }
  check_positions(topology, positions);
  return topology.edge_kinds()[edge] == EdgeKind::Interior ? interior_dihedral(topology, positions, edge) : 0.0;
}

Eigen::VectorXd mesh_features(const MeshTopology& topology, const Eigen::Ref<const Points>& positions) {
  check_positions(topology, positions);
  const int E = topology.edge_count();
  Eigen::VectorXd features = Eigen::VectorXd::Zero(2 * E);
  const auto& edges = topology.edges();
  for (int e = 0; e < E; ++e) {
    if (topology.edge_kinds()[e] == EdgeKind::Interior) features[e] = interior_dihedral(topology, positions, e);
    features[E + e] = edge_length(row(positions, edges(e, 1)) - row(positions, edges(e, 0)));
  }
  return features;
}

void unwrap_angles_across_rows(Eigen::Ref<RowMatrix> angles) {
  const Eigen::Index n = angles.rows();
  if (n < 1) return;
  std::vector<double> sorted(n);
  for (Eigen::Index c = 0; c < angles.cols(); ++c) {
    for (Eigen::Index i = 0; i < n; ++i) sorted[i] = std::remainder(angles(i, c), kTwoPi);
    std::sort(sorted.begin(), sorted.end());
    // The shortest arc holding all values starts after the widest gap between circular neighbours.
    double widest = sorted[0] + kTwoPi - sorted[n - 1];
    double arc_start = sorted[0];
    for (Eigen::Index i = 0; i + 1 < n; ++i) {
      if (sorted[i + 1] - sorted[i] > widest) {
        widest = sorted[i + 1] - sorted[i];
        arc_start = sorted[i + 1];
      }
    }
    const double arc_middle = arc_start + 0.5 * (kTwoPi - widest);
    const double shift = -kTwoPi * std::round(arc_middle / kTwoPi);
    for (Eigen::Index i = 0; i < n; ++i) {
      double value = std::remainder(angles(i, c), kTwoPi);
      if (value < arc_start) value += kTwoPi;
      angles(i, c) = value + shift;
    }
  }
}

RowMatrix pose_features(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& poses) {
  const int V = topology.vertex_count();
  const int E = topology.edge_count();
  if (poses.rows() < 1) throw std::invalid_argument("pose_features needs at least one pose");
  if (poses.cols() != 3 * static_cast<Eigen::Index>(V)) {
    throw std::invalid_argument("each pose must hold 3 x " + std::to_string(V) + " coordinates, got " +
                                std::to_string(poses.cols()));
  }
  RowMatrix features(poses.rows(), 2 * E);
  for (Eigen::Index j = 0; j < poses.rows(); ++j) {
    const std::string pose = "pose " + std::to_string(j);
    if (!poses.row(j).allFinite()) throw std::invalid_argument(pose + " holds a NaN or infinite coordinate");
    Eigen::Map<const Points> positions(poses.row(j).data(), V, 3);
    require_computable(positions, (pose + " positions").c_str());
    features.row(j) = mesh_features(topology, positions).transpose();
  }
  unwrap_angles_across_rows(features.leftCols(E));
  return features;
}

}  // namespace shape_manifold
