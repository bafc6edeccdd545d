#include "manifold/piece_anchors.h"

#include "shape_manifold/rigid_alignment.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace shape_manifold::detail {

namespace {

// Whether weighted points span a plane at least (else a fit's turn about their line is arbitrary).
bool spread_in_a_plane(const Points& points, const Eigen::VectorXd& weights) {
  const Eigen::RowVector3d mean = (weights.transpose() * points) / weights.sum();
  const Points centred = points.rowwise() - mean;
  const Eigen::Matrix3d spread = centred.transpose() * weights.asDiagonal() * centred;
  const Eigen::Vector3d sizes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread, Eigen::EigenvaluesOnly).eigenvalues();
  return sizes[1] > 1e-10 * sizes[2];
}

// The translation taking the weighted mean of `from` to that of `to`.
RigidMotion shift(const Points& from, const Points& to, const Eigen::VectorXd& weights) {
  RigidMotion motion;
  motion.translation = ((weights.transpose() * (to - from)) / weights.sum()).transpose();
  return motion;
}

}  // namespace

PieceAnchors::PieceAnchors(const MeshTopology& topology, const RowMatrix& keyframes) {
  const int V = topology.vertex_count();
  const int P = topology.report().piece_count;
  if (P < 2) return;
  const std::vector<std::vector<int>> rows = piece_vertices(topology);
  const Eigen::Map<const Points> rest(keyframes.row(0).data(), V, 3);
  const double edge = mean_edge_length(topology, rest);
  std::vector<int> order(static_cast<std::size_t>(P));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return rows[a].size() > rows[b].size(); });
  for (int p : order) {
    const std::size_t size = rows[p].size();
    Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
    for (int v : rows[p]) centroid += rest.row(v);
    centroid /= static_cast<double>(size);
    double radius = 0.0;
    for (int v : rows[p]) radius = std::max(radius, (rest.row(v) - centroid).norm());
    const double reach = 2.0 * radius + edge;
    std::vector<std::pair<double, int>> near;
    for (int v = 0; v < V; ++v) {
      const int piece = topology.vertex_piece()[v];
      if (piece < 0 || rows[piece].size() < kLargerBy * size) continue;
      const double distance = (rest.row(v) - centroid).norm();
      if (distance <= reach) near.emplace_back(distance, v);
    }
    if (near.empty()) continue;
    const std::size_t count = std::min<std::size_t>(kAnchors, near.size());
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(count), near.end());
    Anchored anchored{rows[p], {}, Eigen::VectorXd(static_cast<Eigen::Index>(count))};
    for (std::size_t k = 0; k < count; ++k) {
      anchored.anchors.push_back(near[k].second);
      anchored.weights[static_cast<Eigen::Index>(k)] = 1.0 / (near[k].first * near[k].first + edge * edge);
    }
    pieces_.push_back(std::move(anchored));
  }
}

void PieceAnchors::carry(Eigen::Ref<Points> positions, const Eigen::Ref<const Points>& vertex_blend,
                         const Eigen::Ref<const Eigen::VectorXd>& held, const Eigen::Ref<const Eigen::VectorXd>& still) const {
  for (const Anchored& piece : pieces_) {
    Eigen::VectorXd weights = piece.weights;
    if (held.size() && std::all_of(piece.rows.begin(), piece.rows.end(), [&](int v) { return held[v] > 0.0; })) {
      for (std::size_t k = 0; k < piece.anchors.size(); ++k) weights[static_cast<Eigen::Index>(k)] *= still[piece.anchors[k]];
      if (!(weights.sum() > 0.0)) continue;
    }
    const Eigen::Index count = static_cast<Eigen::Index>(piece.anchors.size());
    Points from(count, 3), to(count, 3);
    for (Eigen::Index k = 0; k < count; ++k) {
      from.row(k) = vertex_blend.row(piece.anchors[static_cast<std::size_t>(k)]);
      to.row(k) = positions.row(piece.anchors[static_cast<std::size_t>(k)]);
    }
    const RigidMotion motion = spread_in_a_plane(from, weights) ? fit_rigid_motion(from, to, weights) : shift(from, to, weights);
    for (int v : piece.rows) positions.row(v) = (motion.rotation * positions.row(v).transpose() + motion.translation).transpose();
  }
}

}  // namespace shape_manifold::detail
