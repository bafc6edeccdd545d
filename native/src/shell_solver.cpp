#include "shell_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace shape_manifold::detail {
namespace {

std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(std::max(a, b)) << 32) | static_cast<std::uint64_t>(std::min(a, b));
}

}  // namespace

ShellSolver::ShellSolver(const MeshTopology& topology) {
  const int V = topology.vertex_count();
  // The vertices each residual couples, in the order ShellEnergy::linearize reports them.
  const ShellEnergy probe(topology, Eigen::VectorXd::Ones(2 * topology.edge_count()));
  Eigen::VectorXd residuals;
  std::vector<ResidualGradient> layout;
  probe.linearize(Points::Zero(V, 3), residuals, &layout);

  std::vector<std::uint64_t> keys;
  for (const auto& g : layout) {
    for (int i = 0; i < g.count; ++i) {
      for (int j = 0; j < i; ++j) keys.push_back(pair_key(g.vertices[i], g.vertices[j]));
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  pair_begin_.assign(1, 0);
  for (const auto& g : layout) {
    for (int i = 0; i < g.count; ++i) {
      for (int j = 0; j < i; ++j) {
        const auto key = pair_key(g.vertices[i], g.vertices[j]);
        residual_pairs_.push_back(static_cast<int>(std::lower_bound(keys.begin(), keys.end(), key) - keys.begin()));
      }
    }
    pair_begin_.push_back(static_cast<int>(residual_pairs_.size()));
  }
  pair_vertices_.resize(keys.size());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(6 * V + 9 * keys.size());
  for (int v = 0; v < V; ++v) {
    for (int c = 0; c < 3; ++c) {
      for (int r = c; r < 3; ++r) entries.emplace_back(3 * v + r, 3 * v + c, 0.0);
    }
  }
  for (std::size_t b = 0; b < keys.size(); ++b) {
    const int hi = static_cast<int>(keys[b] >> 32), lo = static_cast<int>(keys[b] & 0xffffffffu);
    pair_vertices_[b] = {hi, lo};
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) entries.emplace_back(3 * hi + r, 3 * lo + c, 0.0);
    }
  }
  normal_.resize(3 * V, 3 * V);
  normal_.setFromTriplets(entries.begin(), entries.end());
  normal_.makeCompressed();
  auto offset = [&](int row, int col) {
    const int* begin = normal_.innerIndexPtr() + normal_.outerIndexPtr()[col];
    const int* end = normal_.innerIndexPtr() + normal_.outerIndexPtr()[col + 1];
    return static_cast<int>(std::lower_bound(begin, end, row) - normal_.innerIndexPtr());
  };
  diagonal_offsets_.resize(3 * V);
  for (int i = 0; i < 3 * V; ++i) diagonal_offsets_[i] = offset(i, i);
  pair_offsets_.resize(3 * keys.size());
  for (std::size_t b = 0; b < keys.size(); ++b) {
    for (int c = 0; c < 3; ++c) pair_offsets_[3 * b + c] = offset(3 * pair_vertices_[b][0], 3 * pair_vertices_[b][1] + c);
  }
  factorization_.analyzePattern(normal_);
}

void ShellSolver::assemble(const Eigen::VectorXd& residuals, const std::vector<ResidualGradient>& gradients) {
  double* values = normal_.valuePtr();
  std::fill(values, values + normal_.nonZeros(), 0.0);
  gradient_.setZero(normal_.rows());
  for (std::size_t k = 0; k < gradients.size(); ++k) {
    const ResidualGradient& g = gradients[k];
    int slot = pair_begin_[k];
    for (int i = 0; i < g.count; ++i) {
      const int v = g.vertices[i];
      gradient_.segment<3>(3 * v) += residuals[k] * g.gradient[i];
      for (int c = 0; c < 3; ++c) {
        for (int r = c; r < 3; ++r) values[diagonal_offsets_[3 * v + c] + (r - c)] += g.gradient[i][r] * g.gradient[i][c];
      }
      for (int j = 0; j < i; ++j, ++slot) {
        const int block = residual_pairs_[slot];
        const bool i_high = pair_vertices_[block][0] == v;
        const Eigen::Vector3d& high = i_high ? g.gradient[i] : g.gradient[j];
        const Eigen::Vector3d& low = i_high ? g.gradient[j] : g.gradient[i];
        for (int c = 0; c < 3; ++c) {
          for (int r = 0; r < 3; ++r) values[pair_offsets_[3 * block + c] + r] += high[r] * low[c];
        }
      }
    }
  }
}

ShellSolveReport ShellSolver::minimize(const ShellEnergy& energy, Points& positions, int max_iterations,
                                       double tolerance) {
  ShellSolveReport report;
  Eigen::VectorXd residuals;
  std::vector<ResidualGradient> gradients;
  energy.linearize(positions, residuals, &gradients);
  double current = residuals.squaredNorm();
  double damping = 1e-6;
  const int V = static_cast<int>(positions.rows());
  while (report.iterations < max_iterations) {
    ++report.iterations;
    assemble(residuals, gradients);
    const Eigen::VectorXd normal_values = Eigen::Map<const Eigen::VectorXd>(normal_.valuePtr(), normal_.nonZeros());
    bool improved = false;
    double next = current;
    Points candidate;
    while (damping < 1e10) {
      // (J^T J + lambda diag(J^T J)) delta = -J^T r; unconstrained vertices get a unit diagonal.
      Eigen::Map<Eigen::VectorXd>(normal_.valuePtr(), normal_.nonZeros()) = normal_values;
      for (int i = 0; i < 3 * V; ++i) {
        double& d = normal_.valuePtr()[diagonal_offsets_[i]];
        d = d > 0.0 ? d * (1.0 + damping) : 1.0;
      }
      factorization_.factorize(normal_);
      if (factorization_.info() != Eigen::Success) {
        damping *= 10.0;
        continue;
      }
      const Eigen::VectorXd step = factorization_.solve(-gradient_);
      candidate = positions + Eigen::Map<const Points>(step.data(), V, 3);
      next = energy.value(candidate);
      if (std::isfinite(next) && next < current) {
        improved = true;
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
    if (decrease <= tolerance * current || current <= 1e-28) {
      report.converged = true;
      break;
    }
  }
  report.energy = current;
  return report;
}

}  // namespace shape_manifold::detail
