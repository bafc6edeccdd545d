#include "solvers/position_solver.h"

#include <cassert>
#include <stdexcept>

namespace shape_manifold::detail {

PositionSolver::PositionSolver(const MeshTopology& topology)
    : triangles_(topology.triangles()), vertex_count_(topology.vertex_count()) {
  const int V = topology.vertex_count();
  reduced_.assign(V, -1);
  std::vector<char> pinned(topology.report().piece_count, 0);
  for (int v = 0; v < V; ++v) {
    const int piece = topology.vertex_piece()[v];
    if (piece < 0) continue;
    if (!pinned[piece]) {
      pinned[piece] = 1;
      continue;
    }
    reduced_[v] = unknowns_++;
  }
  std::vector<Eigen::Triplet<double>> entries;
  for (int t = 0; t < triangles_.rows(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = reduced_[triangles_(t, k)], b = reduced_[triangles_(t, (k + 1) % 3)];
      if (a >= 0) entries.emplace_back(a, a, 1.0);
      if (b >= 0) entries.emplace_back(b, b, 1.0);
      if (a >= 0 && b >= 0) {
        entries.emplace_back(a, b, -1.0);
        entries.emplace_back(b, a, -1.0);
      }
    }
  }
  Eigen::SparseMatrix<double> laplacian(unknowns_, unknowns_);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  if (unknowns_ > 0) {
    laplacian_.compute(laplacian);
    if (laplacian_.info() != Eigen::Success) throw std::runtime_error("reconstruction: Poisson factorisation failed");
  }
}

PositionSolver::SideRows PositionSolver::turned_sides(const LocalTriangles& local, const std::vector<Eigen::Matrix3d>& frames) const {
  SideRows sides(static_cast<int>(triangles_.rows()), 9);
  for (int t = 0; t < static_cast<int>(triangles_.rows()); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3;
      const Eigen::Vector3d side(local.corners(t, 2 * j) - local.corners(t, 2 * k),
                                 local.corners(t, 2 * j + 1) - local.corners(t, 2 * k + 1), 0.0);
      sides.row(t).segment<3>(3 * k) = (frames[t] * side).transpose();
    }
  }
  return sides;
}

PositionSolver::SideRows PositionSolver::sides_of(const Eigen::Ref<const Points>& positions) const {
  SideRows sides(static_cast<int>(triangles_.rows()), 9);
  for (int t = 0; t < static_cast<int>(triangles_.rows()); ++t) {
    for (int k = 0; k < 3; ++k) {
      sides.row(t).segment<3>(3 * k) = positions.row(triangles_(t, (k + 1) % 3)) - positions.row(triangles_(t, k));
    }
  }
  return sides;
}

// x_b - x_a = target side over every triangle side (a, b), in least squares (the normal equations' matrix
// is the graph Laplacian counted once per triangle side).
Points PositionSolver::fit(const SideRows& targets) const {
  Eigen::Matrix<double, Eigen::Dynamic, 3> rhs = Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(unknowns_, 3);
  for (int t = 0; t < static_cast<int>(triangles_.rows()); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d d = targets.row(t).segment<3>(3 * k);
      const int a = reduced_[triangles_(t, k)], b = reduced_[triangles_(t, (k + 1) % 3)];
      if (b >= 0) rhs.row(b) += d;
      if (a >= 0) rhs.row(a) -= d;
    }
  }
  Points positions = Points::Zero(vertex_count_, 3);
  if (unknowns_ == 0) return positions;
  const Eigen::Matrix<double, Eigen::Dynamic, 3> solved = laplacian_.solve(rhs);
  for (int v = 0; v < vertex_count_; ++v) {
    if (reduced_[v] >= 0) positions.row(v) = solved.row(reduced_[v]);
  }
  return positions;
}

Points PositionSolver::solve(const LocalTriangles& local, const std::vector<Eigen::Matrix3d>& frames,
                             const Eigen::Ref<const Points>& reference, const Eigen::VectorXd& trust, double misfit_scale) const {
  const SideRows own = turned_sides(local, frames);
  Points positions = fit(own);
  // Without trust anywhere every lean below is zero.
  if (!(misfit_scale > 0.0) || trust.size() == 0 || !(trust.maxCoeff() > 0.0)) return positions;
  const SideRows leaning = sides_of(reference) - own;
  for (int round = 0; round < kMisfitRounds; ++round) {
    const SideRows fitted = sides_of(positions);
    SideRows targets = own;
    for (int t = 0; t < static_cast<int>(triangles_.rows()); ++t) {
      const double size = own.row(t).norm();
      assert(size > 0.0);  // local triangles have floored sides and repaired heights
      const double misfit = (fitted.row(t) - own.row(t)).norm() / size / misfit_scale;
      const double fit_weight = 1.0 / (1.0 + misfit * misfit);
      targets.row(t) += (1.0 - fit_weight) * trust[t] * leaning.row(t);
    }
    positions = fit(targets);
  }
  return positions;
}

}  // namespace shape_manifold::detail
