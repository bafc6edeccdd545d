#include "solvers/shell_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shape_manifold::detail {
namespace {

// A residual's gradient with each vertex listed once. A bending residual names a vertex twice where
// the hinge's two triangles share all three vertices (a doubled triangle, a two-triangle pillow): its
// gradient there is the sum of both entries, and J^T J gets no off-diagonal block between a vertex
// and itself, which the block pattern does not hold.
ResidualGradient merged(const ResidualGradient& g) {
  ResidualGradient out;
  for (int i = 0; i < g.count; ++i) {
    int k = 0;
    while (k < out.count && out.vertices[k] != g.vertices[i]) ++k;
    if (k == out.count) {
      out.vertices[out.count++] = g.vertices[i];
      out.gradient[k] = g.gradient[i];
    } else {
      out.gradient[k] += g.gradient[i];
    }
  }
  return out;
}

}  // namespace

ShellSolver::ShellSolver(const MeshTopology& topology) {
  const int V = topology.vertex_count();
  // The vertices each residual couples, in the order ShellEnergy::linearize reports them.
  const ShellEnergy probe(topology, Eigen::VectorXd::Ones(2 * topology.edge_count()));
  Eigen::VectorXd residuals;
  std::vector<ResidualGradient> layout;
  probe.linearize(Points::Zero(V, 3), residuals, &layout);
  std::vector<std::vector<int>> neighbours(V);
  for (auto& g : layout) g = merged(g);
  for (const auto& g : layout) {
    for (int i = 0; i < g.count; ++i) {
      for (int j = 0; j < i; ++j) {
        neighbours[g.vertices[i]].push_back(g.vertices[j]);
        neighbours[g.vertices[j]].push_back(g.vertices[i]);
      }
    }
  }
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  normal_ = std::make_unique<BlockCholesky>(std::make_shared<const BlockPattern>(neighbours));
  pair_begin_.assign(1, 0);
  for (const auto& g : layout) {
    for (int i = 0; i < g.count; ++i) {
      for (int j = 0; j < i; ++j) residual_pairs_.push_back(normal_->pattern().off_diagonal_slot(g.vertices[i], g.vertices[j]));
    }
    pair_begin_.push_back(static_cast<int>(residual_pairs_.size()));
  }
}

void ShellSolver::assemble(const Eigen::VectorXd& residuals, const std::vector<ResidualGradient>& gradients) {
  normal_->clear();
  std::vector<Eigen::Matrix3d>& blocks = normal_->values();
  const std::vector<int>& diagonal = normal_->pattern().diagonal_slot;
  gradient_.setZero(3 * static_cast<Eigen::Index>(diagonal.size()));
  for (std::size_t k = 0; k < gradients.size(); ++k) {
    const ResidualGradient g = merged(gradients[k]);
    int slot = pair_begin_[k];
    for (int i = 0; i < g.count; ++i) {
      gradient_.segment<3>(3 * g.vertices[i]) += residuals[k] * g.gradient[i];
      blocks[diagonal[g.vertices[i]]].noalias() += g.gradient[i] * g.gradient[i].transpose();
      for (int j = 0; j < i; ++j, ++slot) {
        const auto [index, transposed] = residual_pairs_[slot];
        // Block (i, j) of J^T J is g_i g_j^T; stored as (j, i) it is the transpose.
        blocks[index].noalias() += transposed ? Eigen::Matrix3d(g.gradient[j] * g.gradient[i].transpose())
                                              : Eigen::Matrix3d(g.gradient[i] * g.gradient[j].transpose());
      }
    }
  }
}

void ShellSolver::damp(double damping) {
  // (J^T J + lambda diag(J^T J)) delta = -J^T r, the damping scaled by the diagonal (Marquardt 1963);
  // vertices on no residual get a unit diagonal.
  const std::vector<int>& diagonal = normal_->pattern().diagonal_slot;
  for (int slot : diagonal) {
    auto d = normal_->values()[slot].diagonal();
    for (int c = 0; c < 3; ++c) d[c] = d[c] > 0.0 ? d[c] * (1.0 + damping) : 1.0;
  }
}

BlockCholesky::Rhs ShellSolver::normal_system(const ShellEnergy& energy, const Points& positions, double damping) {
  Eigen::VectorXd residuals;
  std::vector<ResidualGradient> gradients;
  energy.linearize(positions, residuals, &gradients);
  assemble(residuals, gradients);
  damp(damping);
  BlockCholesky::Rhs rhs = BlockCholesky::Rhs::Zero(gradient_.size(), 3);
  rhs.col(0) = -gradient_;
  return rhs;
}

ShellSolveReport ShellSolver::minimize(const ShellEnergy& energy, Points& positions, int max_iterations,
                                       double tolerance, int threads) {
  ShellSolveReport report;
  Eigen::VectorXd residuals;
  std::vector<ResidualGradient> gradients;
  energy.linearize(positions, residuals, &gradients);
  double current = residuals.squaredNorm();
  double damping = 1e-6;
  const int V = static_cast<int>(positions.rows());
  // A Gauss-Newton step (little damping) this small, against the mesh's size, means the shape no
  // longer changes: stop there. The relative decrease alone never triggers on an energy that is
  // already ~0 (a realisable blend such as a keyframe), which halves at every iteration.
  const double negligible_step = 1e-12 * (positions.colwise().maxCoeff() - positions.colwise().minCoeff()).norm();
  double step_size = 0.0;
  while (report.iterations < max_iterations) {
    ++report.iterations;
    assemble(residuals, gradients);
    const std::vector<Eigen::Matrix3d> undamped = normal_->values();
    BlockCholesky::Rhs rhs = BlockCholesky::Rhs::Zero(3 * V, 3);
    rhs.col(0) = -gradient_;
    bool improved = false;
    double next = current;
    Points candidate;
    while (damping < 1e10) {
      normal_->values() = undamped;
      damp(damping);
      if (!normal_->factorize(threads)) {
        damping *= 10.0;
        continue;
      }
      const Eigen::VectorXd step = normal_->solve(rhs).col(0);
      candidate = positions + Eigen::Map<const Points>(step.data(), V, 3);
      next = energy.value(candidate);
      if (std::isfinite(next) && next < current) {
        improved = true;
        step_size = damping < 1e-3 ? step.cwiseAbs().maxCoeff() : std::numeric_limits<double>::infinity();
        damping = std::max(damping / 3.0, 1e-12);
        break;
      }
      damping *= 4.0;
    }
    if (!improved) {  // no descent left at any damping: at a minimum to working precision
      report.converged = true;
      break;
    }
    const double decrease = current - next;
    positions = candidate;
    current = next;
    energy.linearize(positions, residuals, &gradients);
    if (decrease <= tolerance * current || current <= 1e-28 || step_size <= negligible_step) {
      report.converged = true;
      break;
    }
  }
  report.energy = current;
  return report;
}

}  // namespace shape_manifold::detail
