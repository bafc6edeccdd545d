#include "manifold/still_regions.h"

#include "shape_manifold/rigid_alignment.h"

#include <stdexcept>
#include <algorithm>
#include <vector>

namespace shape_manifold::detail {
namespace {

// Pull of every free vertex towards no correction, against the Laplacian's unit edge weights: keeps
// the matrix definite on pieces without held vertices, where the correction is then 0.
constexpr double kRestPull = 1e-9;
// Weight of all other vertices together in the rigid fit, against the held ones' (1 each, times the
// placement weights): decides the turn about an axis that the held vertices alone leave open (two of
// them, or all on a line), and nothing else.
constexpr double kFitBackground = 1e-3;

// Vertices on a face that no keyframe puts further than StillRegions::kStill of their mean edge length
// (in keyframe 0) from their place in keyframe 0.
std::vector<char> still_vertices(const MeshTopology& topology, const RowMatrix& keyframes) {
  const int V = topology.vertex_count();
  const auto& edges = topology.edges();
  auto position = [&](Eigen::Index j, int v) { return Eigen::Vector3d(keyframes(j, 3 * v), keyframes(j, 3 * v + 1), keyframes(j, 3 * v + 2)); };
  Eigen::VectorXd length_sum = Eigen::VectorXd::Zero(V), edge_count = Eigen::VectorXd::Zero(V);
  for (int e = 0; e < topology.edge_count(); ++e) {
    const double length = (position(0, edges(e, 1)) - position(0, edges(e, 0))).norm();
    for (int side = 0; side < 2; ++side) {
      length_sum[edges(e, side)] += length;
      edge_count[edges(e, side)] += 1.0;
    }
  }
  std::vector<char> still(V, 0);
  for (int v = 0; v < V; ++v) {
    if (edge_count[v] == 0.0) continue;  // a loose vertex: placed on the blend already
    const double tolerance = StillRegions::kStill * length_sum[v] / edge_count[v];
    still[v] = 1;
    for (Eigen::Index j = 1; j < keyframes.rows() && still[v]; ++j) still[v] = (position(j, v) - position(0, v)).norm() <= tolerance;
  }
  return still;
}

}  // namespace

StillRegions::StillRegions(const MeshTopology& topology, const RowMatrix& keyframes) {
  const int V = topology.vertex_count();
  const auto& edges = topology.edges();
  const std::vector<char> still = still_vertices(topology, keyframes);
  // Regions, not points: a vertex is held when its neighbours are still too, so that a vertex that
  // merely happens to stay in every keyframe (a contact point of captured poses) holds nothing.
  still_ = Eigen::Map<const Eigen::Matrix<char, Eigen::Dynamic, 1>>(still.data(), V).cast<double>();
  held_ = still_;
  for (int e = 0; e < topology.edge_count(); ++e) {
    if (!still[edges(e, 0)] || !still[edges(e, 1)]) held_[edges(e, 0)] = held_[edges(e, 1)] = 0.0;
  }
  held_count_ = static_cast<int>(held_.sum());
  if (held_count_ == 0) return;
  for (std::vector<int>& piece : piece_vertices(topology)) {
    if (std::any_of(piece.begin(), piece.end(), [&](int v) { return held_[v] > 0.0; })) held_pieces_.push_back(std::move(piece));
  }
  factor_correction(topology);
}

void StillRegions::factor_correction(const MeshTopology& topology) {
  const int V = topology.vertex_count();
  const auto& edges = topology.edges();
  std::vector<int> unknown(V, -1), held_index(V, -1);
  for (int v = 0; v < V; ++v) {
    if (held_[v] > 0.0) {
      held_index[v] = static_cast<int>(held_vertices_.size());
      held_vertices_.push_back(v);
    } else {
      unknown[v] = static_cast<int>(free_.size());
      free_.push_back(v);
    }
  }
  std::vector<Eigen::Triplet<double>> free_entries, coupling_entries;
  for (int e = 0; e < topology.edge_count(); ++e) {
    for (int side = 0; side < 2; ++side) {
      const int a = edges(e, side), b = edges(e, 1 - side);
      if (unknown[a] < 0) continue;
      free_entries.emplace_back(unknown[a], unknown[a], 1.0);
      if (unknown[b] >= 0) {
        free_entries.emplace_back(unknown[a], unknown[b], -1.0);
      } else {
        coupling_entries.emplace_back(unknown[a], held_index[b], -1.0);
      }
    }
  }
  const int F = static_cast<int>(free_.size());
  for (int f = 0; f < F; ++f) free_entries.emplace_back(f, f, kRestPull);
  coupling_.resize(F, static_cast<Eigen::Index>(held_vertices_.size()));
  coupling_.setFromTriplets(coupling_entries.begin(), coupling_entries.end());
  if (F == 0) return;
  Eigen::SparseMatrix<double> matrix(F, F);
  matrix.setFromTriplets(free_entries.begin(), free_entries.end());
  correction_.compute(matrix);
  if (correction_.info() != Eigen::Success) throw std::runtime_error("still regions: the correction's matrix cannot be factored");
}

void StillRegions::hold(Eigen::Ref<Points> positions, const Eigen::Ref<const Points>& vertex_blend,
                        const Eigen::Ref<const Eigen::VectorXd>& placement_weights) const {
  if (held_count_ == 0) return;
  const double background = kFitBackground * held_count_ / static_cast<double>(held_.size());
  Eigen::VectorXd fit_weights = (held_.array() + background).matrix();
  if (placement_weights.size()) fit_weights = fit_weights.cwiseProduct(placement_weights);
  for (const std::vector<int>& rows : held_pieces_) {
    const RigidMotion motion = fit_rigid_motion(positions, vertex_blend, fit_weights, rows);
    for (int v : rows) positions.row(v) = (motion.rotation * positions.row(v).transpose() + motion.translation).transpose();
  }
  Eigen::Matrix<double, Eigen::Dynamic, 3> offsets(held_vertices_.size(), 3);
  for (std::size_t h = 0; h < held_vertices_.size(); ++h) {
    offsets.row(h) = vertex_blend.row(held_vertices_[h]) - positions.row(held_vertices_[h]);
    positions.row(held_vertices_[h]) = vertex_blend.row(held_vertices_[h]);
  }
  if (free_.empty()) return;
  const Eigen::Matrix<double, Eigen::Dynamic, 3> correction = correction_.solve(-(coupling_ * offsets));
  for (std::size_t f = 0; f < free_.size(); ++f) positions.row(free_[f]) += correction.row(f);
}

}  // namespace shape_manifold::detail
