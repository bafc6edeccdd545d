#include "shape_manifold/shell_energy.h"

#include "core/local_triangles.h"
#include "shape_manifold/mesh_features.h"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>

namespace shape_manifold {
namespace {

Eigen::Vector3d at(const Eigen::Ref<const Points>& x, int v) { return x.row(v).transpose(); }

// Vertices of the hinge of interior edge e: v0 -> v1 along the edge, c opposite in the first triangle,
// d opposite in the second.
std::array<int, 4> hinge_vertices(const MeshTopology& topology, int e) {
  const int v0 = topology.edges()(e, 0), v1 = topology.edges()(e, 1);
  auto opposite = [&](int t) {
    const auto& tri = topology.triangles();
    for (int k = 0; k < 3; ++k) {
      if (tri(t, k) != v0 && tri(t, k) != v1) return tri(t, k);
    }
    return -1;
  };
  return {v0, v1, opposite(topology.edge_triangles()(e, 0)), opposite(topology.edge_triangles()(e, 1))};
}

}  // namespace

ShellEnergy::ShellEnergy(const MeshTopology& topology, const Eigen::Ref<const Eigen::VectorXd>& features,
                         double bending_weight, double area_weight, double min_relative_height)
    : topology_(&topology) {
  const int E = topology.edge_count();
  detail::check_target_features(features, E);
  if (!(std::isfinite(bending_weight) && bending_weight >= 0.0)) {
    throw std::invalid_argument("bending weight must be finite and >= 0, got " + std::to_string(bending_weight));
  }
  if (!(std::isfinite(area_weight) && area_weight >= 0.0)) {
    throw std::invalid_argument("area weight must be finite and >= 0, got " + std::to_string(area_weight));
  }
  target_angles_ = features.head(E);
  target_lengths_ = detail::floored_lengths(features.tail(E));
  const detail::LocalTriangles local = detail::build_local_triangles(topology, target_lengths_, min_relative_height);
  const auto& interior = topology.interior_edges();
  const Eigen::Index first_area = E + static_cast<Eigen::Index>(interior.size());
  target_areas_ = local.areas;
  weights_.resize(first_area + topology.triangle_count());
  weights_.head(E) = target_lengths_.cwiseInverse();
  for (int t = 0; t < topology.triangle_count(); ++t) {
    // A target area that underflows to 0 (lengths near the smallest doubles) has no relative change.
    weights_[first_area + t] = target_areas_[t] > 0.0 ? std::sqrt(area_weight) / target_areas_[t] : 0.0;
  }
  for (std::size_t i = 0; i < interior.size(); ++i) {
    const int e = interior[i];
    const double area = (local.areas[topology.edge_triangles()(e, 0)] + local.areas[topology.edge_triangles()(e, 1)]) / 3.0;
    weights_[E + i] = std::sqrt(bending_weight * target_lengths_[e] * target_lengths_[e] / area);
  }
}

void ShellEnergy::anchor(const Eigen::Ref<const Points>& anchor, double rho) {
  const MeshTopology& topology = *topology_;
  const int V = topology.vertex_count();
  if (anchor.rows() != V) throw std::invalid_argument("anchor needs " + std::to_string(V) + " rows");
  require_finite(anchor, "anchor");
  if (!(std::isfinite(rho) && rho >= 0.0)) {
    throw std::invalid_argument("anchor weight must be finite and >= 0, got " + std::to_string(rho));
  }
  if (rho == 0.0) {
    anchor_.resize(0, 3);
    anchor_weights_.resize(0);
    return;
  }
  Eigen::VectorXd length_sum = Eigen::VectorXd::Zero(V), edge_count = Eigen::VectorXd::Zero(V);
  for (int e = 0; e < topology.edge_count(); ++e) {
    for (int side = 0; side < 2; ++side) {
      length_sum[topology.edges()(e, side)] += target_lengths_[e];
      edge_count[topology.edges()(e, side)] += 1.0;
    }
  }
  anchor_ = anchor;
  anchor_weights_.resize(V);
  for (int v = 0; v < V; ++v) {
    anchor_weights_[v] = edge_count[v] > 0.0 ? std::sqrt(rho) * edge_count[v] / length_sum[v] : 0.0;
  }
}

void ShellEnergy::linearize(const Eigen::Ref<const Points>& x, Eigen::VectorXd& residuals,
                            std::vector<ResidualGradient>* gradients) const {
  const MeshTopology& topology = *topology_;
  const int E = topology.edge_count();
  const auto& interior = topology.interior_edges();
  residuals.resize(residual_count());
  if (gradients) gradients->resize(residual_count());
  for (int e = 0; e < E; ++e) {
    const int a = topology.edges()(e, 0), b = topology.edges()(e, 1);
    const Eigen::Vector3d d = at(x, b) - at(x, a);
    const double length = d.norm();
    residuals[e] = weights_[e] * (length - target_lengths_[e]);
    if (gradients) {
      ResidualGradient& g = (*gradients)[e];
      g.count = 2;
      g.vertices = {a, b, 0, 0};
      const Eigen::Vector3d unit = length > 0.0 ? Eigen::Vector3d(d / length) : Eigen::Vector3d::Zero();
      g.gradient[0] = -weights_[e] * unit;
      g.gradient[1] = weights_[e] * unit;
    }
  }
  for (std::size_t i = 0; i < interior.size(); ++i) {
    const int e = interior[i];
    const int r = E + static_cast<int>(i);
    const std::array<int, 4> v = hinge_vertices(topology, e);
    const Eigen::Vector3d x0 = at(x, v[0]), x1 = at(x, v[1]), xc = at(x, v[2]), xd = at(x, v[3]);
    const Eigen::Vector3d edge = x1 - x0;
    const Eigen::Vector3d n1 = edge.cross(xc - x0);
    const Eigen::Vector3d n2 = (x0 - x1).cross(xd - x1);
    const double length = edge.norm();
    const double theta = length > 0.0 ? std::atan2(edge.dot(n1.cross(n2)) / length, n1.dot(n2)) : 0.0;
    residuals[r] = weights_[r] * std::remainder(theta - target_angles_[e], 2.0 * M_PI);
    if (!gradients) continue;
    ResidualGradient& g = (*gradients)[r];
    g.count = 4;
    g.vertices = v;
    const double s1 = n1.squaredNorm(), s2 = n2.squaredNorm();
    if (!(length > 0.0 && s1 > 0.0 && s2 > 0.0)) {
      g.gradient.fill(Eigen::Vector3d::Zero());
      continue;
    }
    // Gradient of the dihedral angle (Bridson et al. 2003): the opposite vertices move along their
    // normals, the edge vertices by their projections onto the edge.
    const Eigen::Vector3d gc = -length / s1 * n1;
    const Eigen::Vector3d gd = -length / s2 * n2;
    const double tc = (xc - x0).dot(edge) / (length * length);
    const double td = (xd - x0).dot(edge) / (length * length);
    g.gradient[2] = weights_[r] * gc;
    g.gradient[3] = weights_[r] * gd;
    g.gradient[0] = -weights_[r] * ((1.0 - tc) * gc + (1.0 - td) * gd);
    g.gradient[1] = -weights_[r] * (tc * gc + td * gd);
  }
  const auto& triangles = topology.triangles();
  const int first_area = E + static_cast<int>(interior.size());
  for (int t = 0; t < topology.triangle_count(); ++t) {
    const int r = first_area + t;
    const std::array<int, 3> v{triangles(t, 0), triangles(t, 1), triangles(t, 2)};
    const Eigen::Vector3d a = at(x, v[0]), b = at(x, v[1]), c = at(x, v[2]);
    const Eigen::Vector3d normal = (b - a).cross(c - a);  // twice the area, along the normal
    const double doubled = normal.norm();
    residuals[r] = weights_[r] * (0.5 * doubled - target_areas_[t]);
    if (!gradients) continue;
    ResidualGradient& g = (*gradients)[r];
    g.count = 3;
    g.vertices = {v[0], v[1], v[2], 0};
    // d|T| / d corner = (unit normal x opposite side) / 2, the side taken in the triangle's orientation.
    const Eigen::Vector3d unit = doubled > 0.0 ? Eigen::Vector3d(normal / doubled) : Eigen::Vector3d::Zero();
    g.gradient[0] = 0.5 * weights_[r] * unit.cross(c - b);
    g.gradient[1] = 0.5 * weights_[r] * unit.cross(a - c);
    g.gradient[2] = 0.5 * weights_[r] * unit.cross(b - a);
    g.gradient[3].setZero();
  }
  const int first_anchor = static_cast<int>(weights_.size());
  for (Eigen::Index v = 0; v < anchor_weights_.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      const int r = first_anchor + 3 * static_cast<int>(v) + c;
      residuals[r] = anchor_weights_[v] * (x(v, c) - anchor_(v, c));
      if (!gradients) continue;
      ResidualGradient& g = (*gradients)[r];
      g.count = 1;
      g.vertices = {static_cast<int>(v), 0, 0, 0};
      g.gradient.fill(Eigen::Vector3d::Zero());
      g.gradient[0][c] = anchor_weights_[v];
    }
  }
}

double ShellEnergy::value(const Eigen::Ref<const Points>& positions) const {
  Eigen::VectorXd residuals;
  linearize(positions, residuals, nullptr);
  return residuals.squaredNorm();
}

double ShellEnergy::max_relative_length_error(const Eigen::Ref<const Points>& positions) const {
  Eigen::VectorXd residuals;
  linearize(positions, residuals, nullptr);
  return residuals.head(topology_->edge_count()).cwiseAbs().maxCoeff();
}

double ShellEnergy::mean_relative_length_error(const Eigen::Ref<const Points>& positions) const {
  Eigen::VectorXd residuals;
  linearize(positions, residuals, nullptr);
  return residuals.head(topology_->edge_count()).cwiseAbs().mean();
}

double shell_energy(const MeshTopology& topology, const Eigen::Ref<const Points>& positions,
                    const Eigen::Ref<const Eigen::VectorXd>& features, double bending_weight, double area_weight) {
  if (positions.rows() != topology.vertex_count()) {
    throw std::invalid_argument("positions need " + std::to_string(topology.vertex_count()) + " rows");
  }
  require_finite(positions, "positions");
  return ShellEnergy(topology, features, bending_weight, area_weight).value(positions);
}

}  // namespace shape_manifold
