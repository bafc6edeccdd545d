#pragma once
// Levenberg-Marquardt minimisation of the discrete-shell energy, the accurate reconstruction mode.
// The sparsity of J^T J depends on connectivity only: it is laid out and analysed once. Internal.

#include "shape_manifold/shell_energy.h"

#include <Eigen/SparseCholesky>

#include <vector>

namespace shape_manifold::detail {

struct ShellSolveReport {
  int iterations = 0;
  bool converged = false;
  double energy = 0.0;
};

class ShellSolver {
 public:
  explicit ShellSolver(const MeshTopology& topology);
  // Improves `positions` (#V x 3) in place until an iteration lowers the energy by less than
  // `tolerance` times itself or `max_iterations` have run.
  ShellSolveReport minimize(const ShellEnergy& energy, Points& positions, int max_iterations, double tolerance);

 private:
  void assemble(const Eigen::VectorXd& residuals, const std::vector<ResidualGradient>& gradients);

  Eigen::SparseMatrix<double> normal_;        // lower triangle of J^T J, fixed pattern
  Eigen::VectorXd gradient_;                  // J^T r
  std::vector<int> diagonal_offsets_;         // value index of entry (3v + c, 3v + c); column c rows follow
  std::vector<int> pair_offsets_;             // per vertex pair block and column: value index of its first row
  std::vector<int> residual_pairs_;           // per residual, block ids of its vertex pairs (see pair_begin_)
  std::vector<int> pair_begin_;
  std::vector<std::array<int, 2>> pair_vertices_;  // (higher, lower) vertex of each pair block
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> factorization_;
};

}  // namespace shape_manifold::detail
