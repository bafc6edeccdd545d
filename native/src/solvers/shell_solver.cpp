#include "solvers/shell_solver.h"

#include <algorithm>
#include <cmath>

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

// An energy this small is a realisable blend (a keyframe) met to rounding: nothing left to do.
constexpr double kNegligibleEnergy = 1e-28;
// Decrease per residual that rounding alone accounts for (residuals are scale-free, of order 1 at
// most, computed to about 1e-13): a promise below this many times the residual count is noise.
constexpr double kRoundingDecreasePerResidual = 1e-26;
// Marquardt damping of the first iteration, relative to diag(H), and the floor it may fall to. The
// start is the fast result, close to a minimum, and the model holds the stretched edges' curvature, so
// the first steps are damped little; less damping still (1e-8) is faster, but its first long steps
// reach other minima, further from the fast result (and, on captured motion, from the true frames).
constexpr double kInitialDamping = 1e-4;
constexpr double kSmallestDamping = 1e-12;
constexpr double kLargestDamping = 1e12;
// Armijo constant: an accepted step must deliver this fraction of the decrease its model predicts.
constexpr double kSufficientDecrease = 1e-4;
// Halvings of the step tried before its damping is raised and the system factored again.
constexpr int kLineSearchHalvings = 12;

}  // namespace

ShellSolver::ShellSolver(const MeshTopology& topology) : edge_count_(topology.edge_count()) {
  const int V = topology.vertex_count();
  // The vertices each residual couples, in the order ShellEnergy::linearize reports them.
  ShellEnergy probe(topology, Eigen::VectorXd::Ones(2 * topology.edge_count()));
  probe.anchor(Points::Zero(V, 3), 1.0);  // an anchored energy has the most residuals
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

void ShellSolver::assemble(const Points& positions, const Eigen::VectorXd& residuals,
                           const std::vector<ResidualGradient>& gradients) {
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
    if (static_cast<int>(k) < edge_count_ && residuals[k] > 0.0) {
      add_stretch_curvature(positions, residuals[k], g, pair_begin_[k]);
    }
  }
}

void ShellSolver::add_stretch_curvature(const Points& positions, double residual, const ResidualGradient& g, int slot) {
  // r = w (l - L) has the Hessian w (I - u u^T) / l on the edge's two vertices (+ on the diagonal
  // blocks, - off it), u the unit edge: r times it is the part of the energy's curvature that J^T J
  // leaves out. It is positive semi-definite where the edge is stretched (r > 0), which is the only
  // case the caller adds, so that the matrix stays positive definite (a projected Newton model).
  const double weight = g.gradient[1].norm();
  const double length = (positions.row(g.vertices[1]) - positions.row(g.vertices[0])).norm();
  if (!(weight > 0.0 && length > 0.0)) return;
  const Eigen::Vector3d u = g.gradient[1] / weight;
  const Eigen::Matrix3d block = (residual * weight / length) * (Eigen::Matrix3d::Identity() - u * u.transpose());
  std::vector<Eigen::Matrix3d>& blocks = normal_->values();
  const std::vector<int>& diagonal = normal_->pattern().diagonal_slot;
  blocks[diagonal[g.vertices[0]]] += block;
  blocks[diagonal[g.vertices[1]]] += block;
  blocks[residual_pairs_[slot].first] -= block;
}

Eigen::VectorXd ShellSolver::diagonal_entries() const {
  const std::vector<int>& diagonal = normal_->pattern().diagonal_slot;
  Eigen::VectorXd entries(3 * diagonal.size());
  for (std::size_t v = 0; v < diagonal.size(); ++v) entries.segment<3>(3 * v) = normal_->values()[diagonal[v]].diagonal();
  return entries;
}

Eigen::VectorXd ShellSolver::damp(const Eigen::VectorXd& undamped, double damping) {
  // (H + lambda diag(H)) delta = -J^T r, the damping scaled by the diagonal (Marquardt 1963);
  // vertices on no residual get a unit diagonal. Only the diagonal changes with lambda, so a retry
  // with another lambda rewrites it alone.
  const std::vector<int>& diagonal = normal_->pattern().diagonal_slot;
  Eigen::VectorXd added(undamped.size());
  for (std::size_t v = 0; v < diagonal.size(); ++v) {
    auto d = normal_->values()[diagonal[v]].diagonal();
    for (int c = 0; c < 3; ++c) {
      const double entry = undamped[3 * v + c];
      added[3 * v + c] = entry > 0.0 ? damping * entry : 1.0;
      d[c] = entry + added[3 * v + c];
    }
  }
  return added;
}

BlockCholesky::Rhs ShellSolver::normal_system(const ShellEnergy& energy, const Points& positions, double damping) {
  Eigen::VectorXd residuals;
  std::vector<ResidualGradient> gradients;
  energy.linearize(positions, residuals, &gradients);
  assemble(positions, residuals, gradients);
  damp(diagonal_entries(), damping);
  BlockCholesky::Rhs rhs = BlockCholesky::Rhs::Zero(gradient_.size(), 3);
  rhs.col(0) = -gradient_;
  return rhs;
}

ShellSolveReport ShellSolver::minimize(const ShellEnergy& energy, Points& positions, int max_iterations,
                                       double tolerance, int threads, const Cancellation* cancellation) {
  ShellSolveReport report;
  Eigen::VectorXd residuals;
  std::vector<ResidualGradient> gradients;
  energy.linearize(positions, residuals, &gradients);
  double current = residuals.squaredNorm();
  const int V = static_cast<int>(positions.rows());
  // Levenberg-Marquardt with Marquardt's scaling and Nielsen's damping update (Madsen, Nielsen and
  // Tingleff 2004, "Methods for non-linear least squares problems", section 3.2).
  double damping = kInitialDamping, growth = 2.0;
  const double noise = kRoundingDecreasePerResidual * static_cast<double>(residuals.size());
  while (current > kNegligibleEnergy && report.iterations < max_iterations) {
    check_cancellation(cancellation);
    ++report.iterations;
    assemble(positions, residuals, gradients);
    const Eigen::VectorXd undamped = diagonal_entries();
    bool moved = false;
    while (!moved && damping < kLargestDamping) {
      const Eigen::VectorXd scale = damp(undamped, damping);
      if (!normal_->factorize(threads)) {
        damping *= growth;
        growth *= 2.0;
        continue;
      }
      const Eigen::VectorXd step = normal_->solve_vector(-gradient_);
      // Decrease of the quadratic model |r|^2 + 2 g.step + step^T H step over the step, with
      // step^T H step = -g.step - step^T Lambda step from the damped system.
      const double along = gradient_.dot(step);
      const double predicted = -along + step.dot(scale.cwiseProduct(step));
      // Convergence test on the gradient: the model, whose gradient at the current positions is the
      // energy's, promises less than `tolerance` of the energy (a scale-free measure of |J^T r| in
      // the metric of H; it goes to 0 at a minimum whether or not the energy does). Damping
      // shrinks the step and so the promise by about 1 + lambda: that much is put back.
      if (!((1.0 + damping) * predicted > tolerance * current + noise)) {
        report.converged = true;
        report.energy = current;
        return report;
      }
      // Backtracking along the step: the model is good except where the step turns a nearly
      // degenerate triangle over, which changes its dihedral angles by pi at once; a shorter step
      // keeps the factorisation instead of raising the damping and factoring again.
      double alpha = 1.0, next = current;
      Points candidate;
      for (int k = 0; k <= kLineSearchHalvings && !moved; ++k, alpha *= 0.5) {
        candidate = positions + alpha * Eigen::Map<const Points>(step.data(), V, 3);
        next = energy.value(candidate);
        moved = std::isfinite(next) && current - next >= kSufficientDecrease * alpha * predicted;
      }
      if (!moved) {
        damping *= growth;
        growth *= 2.0;
        continue;
      }
      alpha *= 2.0;  // undo the loop's last halving
      if (alpha == 1.0) {
        const double gain = (current - next) / predicted;
        damping = std::max(damping * std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3)), kSmallestDamping);
      }
      growth = 2.0;
      positions = std::move(candidate);
      current = next;
    }
    if (!moved) break;  // no descent at any damping: stuck, not converged
    energy.linearize(positions, residuals, &gradients);
  }
  report.converged = current <= kNegligibleEnergy;
  report.energy = current;
  return report;
}

}  // namespace shape_manifold::detail
