#pragma once
// Levenberg-Marquardt minimisation of the discrete-shell energy, the accurate reconstruction mode:
// one factorisation per iteration as a rule, the step shortened by backtracking where the model
// fails rather than refactored with more damping.
// The model's matrix H is J^T J plus the curvature of the stretched edges' length residuals (a
// projected Newton model: the part of the energy's Hessian that J^T J leaves out and that is positive
// semi-definite). It is made of 3 x 3 blocks over vertex pairs that share a residual; its pattern
// depends on connectivity only and is analysed once (block Cholesky). Internal.

#include "shape_manifold/cancellation.h"
#include "solvers/block_cholesky.h"
#include "shape_manifold/shell_energy.h"

#include <memory>
#include <utility>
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
  // Improves `positions` (#V x 3) in place until the linear model of the residuals promises a
  // decrease below `tolerance` times the energy (converged: the gradient test) or `max_iterations`
  // have run; factors on `threads` threads (1 or 2). Checks `cancellation` (may be null) before each
  // iteration and throws Cancelled once it is requested.
  ShellSolveReport minimize(const ShellEnergy& energy, Points& positions, int max_iterations, double tolerance,
                            int threads, const Cancellation* cancellation = nullptr);
  // The damped system that minimize() factors at `positions`: H + damping diag(H) (a unit diagonal
  // for vertices on no residual) assembled into normal(), not factored, and the right-hand side
  // -J^T r in column 0 of the result (columns 1 and 2 zero; minimize() solves column 0 alone), so
  // that tests and benchmarks can give other solvers the same system.
  BlockCholesky::Rhs normal_system(const ShellEnergy& energy, const Points& positions, double damping);
  BlockCholesky& normal() { return *normal_; }

 private:
  void assemble(const Points& positions, const Eigen::VectorXd& residuals,
                const std::vector<ResidualGradient>& gradients);
  // Adds residual * Hessian of a stretched edge's length residual `g` (its block pair at `slot` of
  // residual_pairs_) to normal().
  void add_stretch_curvature(const Points& positions, double residual, const ResidualGradient& g, int slot);
  // The 3#V diagonal entries of the matrix now in normal().
  Eigen::VectorXd diagonal_entries() const;
  // Sets the diagonal of normal() to the `undamped` entries of H plus the damping; returns what it
  // added to each.
  Eigen::VectorXd damp(const Eigen::VectorXd& undamped, double damping);

  int edge_count_;                                     // length residuals come first, one per edge
  std::unique_ptr<BlockCholesky> normal_;              // H (+ damping) and its factorisation
  Eigen::VectorXd gradient_;                           // J^T r
  std::vector<std::pair<int, bool>> residual_pairs_;   // per residual, per vertex pair (i > j): block slot, transposed
  std::vector<int> pair_begin_;                        // residual k's pairs start at pair_begin_[k]
};

}  // namespace shape_manifold::detail
