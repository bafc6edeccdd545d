/// @file layout_relaxation.cpp
/// Tutte start, then gradient descent on the symmetric Dirichlet energy, then a similarity fit.

#include "shape_manifold/layout_relaxation.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace shape_manifold {
namespace {

using Matrix2 = Eigen::Matrix2d;

/// The points of the boundary loop in order (counter-clockwise for counter-clockwise triangles).
/// @throws std::invalid_argument unless the triangles form a disk over all n points.
std::vector<int> disk_boundary(int n, const Eigen::Ref<const Triangles>& triangles) {
  std::map<std::pair<int, int>, int> directed;  // (from, to) -> uses
  std::vector<bool> used(n, false);
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = triangles(t, k), b = triangles(t, (k + 1) % 3);
      if (a < 0 || a >= n) throw std::invalid_argument("triangle " + std::to_string(t) + " uses point " + std::to_string(a) + ", outside [0, " + std::to_string(n) + ")");
      if (a == b) throw std::invalid_argument("triangle " + std::to_string(t) + " uses point " + std::to_string(a) + " twice");
      if (++directed[{a, b}] > 1) {
        throw std::invalid_argument("edge " + std::to_string(a) + "-" + std::to_string(b) +
                                    " is used twice in one direction: the triangles are not a consistently oriented disk");
      }
      used[a] = true;
    }
  }
  for (int i = 0; i < n; ++i) {
    if (!used[i]) throw std::invalid_argument("point " + std::to_string(i) + " lies on no triangle");
  }
  std::map<int, int> next;  // boundary edges: no triangle on their other side
  for (const auto& [edge, uses] : directed) {
    if (directed.count({edge.second, edge.first}) == 0 && !next.emplace(edge.first, edge.second).second) {
      throw std::invalid_argument("point " + std::to_string(edge.first) + " is pinched between two boundary loops: the triangles are not a disk");
    }
  }
  const std::size_t edge_count = (directed.size() - next.size()) / 2 + next.size();
  const long euler = static_cast<long>(n) - static_cast<long>(edge_count) + static_cast<long>(triangles.rows());
  std::vector<int> loop;
  bool closed = false;
  for (int point = next.empty() ? -1 : next.begin()->first; point != -1 && loop.size() <= next.size();) {
    loop.push_back(point);
    const auto step = next.find(point);
    point = step == next.end() ? -1 : step->second;
    closed = point == loop.front();
    if (closed) break;
  }
  if (!closed || loop.size() != next.size() || euler != 1) {
    throw std::invalid_argument("the triangles do not form a disk (one boundary loop, no holes or handles)");
  }
  return loop;
}

/// Tutte embedding: the boundary loop evenly on a circle enclosing area `area`, every interior point
/// at the mean of its neighbours (a valid embedding of any disk, Tutte 1963).
Points2 tutte_embedding(int n, const Eigen::Ref<const Triangles>& triangles, const std::vector<int>& loop, double area) {
  Points2 positions = Points2::Zero(n, 2);
  const double radius = std::sqrt(area / M_PI);
  std::vector<int> interior_index(n, -1);
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const double angle = 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(loop.size());
    positions.row(loop[k]) << radius * std::cos(angle), radius * std::sin(angle);
    interior_index[loop[k]] = -2;
  }
  int interior = 0;
  for (int i = 0; i < n; ++i) {
    if (interior_index[i] == -1) interior_index[i] = interior++;
  }
  if (interior == 0) return positions;
  Eigen::MatrixXd laplacian = Eigen::MatrixXd::Zero(interior, interior);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(interior, 2);
  std::map<std::pair<int, int>, bool> seen;
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = triangles(t, k), b = triangles(t, (k + 1) % 3);
      if (!seen.emplace(std::minmax(a, b), true).second) continue;
      for (const auto& [from, to] : {std::pair{a, b}, std::pair{b, a}}) {
        const int row = interior_index[from];
        if (row < 0) continue;
        laplacian(row, row) += 1.0;
        if (interior_index[to] >= 0) laplacian(row, interior_index[to]) -= 1.0;
        else rhs.row(row) += positions.row(to);
      }
    }
  }
  const Eigen::MatrixXd solved = laplacian.ldlt().solve(rhs);
  for (int i = 0; i < n; ++i) {
    if (interior_index[i] >= 0) positions.row(i) = solved.row(interior_index[i]);
  }
  return positions;
}

/// Inverse of the unit equilateral triangle's edge matrix [e1 e2] = [[1, 1/2], [0, sqrt(3)/2]].
const Matrix2& equilateral_inverse() {
  static const Matrix2 inverse = (Matrix2() << 1.0, 0.5, 0.0, std::sqrt(3.0) / 2.0).finished().inverse();
  return inverse;
}

/// Symmetric Dirichlet energy of the layout and, if `gradient` is given, its gradient (#n x 2);
/// infinite when a triangle is degenerate or clockwise. For 2x2 maps |J^-1|^2 = |J|^2 / det(J)^2.
double dirichlet_energy(const Points2& positions, const Eigen::Ref<const Triangles>& triangles, Points2* gradient) {
  if (gradient) gradient->setZero(positions.rows(), 2);
  double energy = 0.0;
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    const int a = triangles(t, 0), b = triangles(t, 1), c = triangles(t, 2);
    Matrix2 edges;
    edges.col(0) = (positions.row(b) - positions.row(a)).transpose();
    edges.col(1) = (positions.row(c) - positions.row(a)).transpose();
    const Matrix2 map = edges * equilateral_inverse();
    const double det = map.determinant();
    if (!(det > 0.0)) return std::numeric_limits<double>::infinity();
    const double squared = map.squaredNorm();
    energy += squared * (1.0 + 1.0 / (det * det));
    if (!gradient) continue;
    Matrix2 cofactor;  // d det / d map
    cofactor << map(1, 1), -map(1, 0), -map(0, 1), map(0, 0);
    const Matrix2 along_map = 2.0 * (1.0 + 1.0 / (det * det)) * map - 2.0 * squared / (det * det * det) * cofactor;
    const Matrix2 along_edges = along_map * equilateral_inverse().transpose();
    gradient->row(b) += along_edges.col(0).transpose();
    gradient->row(c) += along_edges.col(1).transpose();
    gradient->row(a) -= (along_edges.col(0) + along_edges.col(1)).transpose();
  }
  return energy;
}

/// Gradient descent with backtracking; the step grows after each success, so it adapts to the scale.
Points2 minimise_dirichlet(Points2 positions, const Eigen::Ref<const Triangles>& triangles, const LayoutRelaxationOptions& options) {
  Points2 gradient, trial;
  double energy = dirichlet_energy(positions, triangles, &gradient);
  if (!std::isfinite(energy)) throw std::runtime_error("layout relaxation: the Tutte start has a degenerate triangle");
  double step = 1e-2;
  constexpr double kSmallestStep = 1e-30;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    double trial_energy = energy;
    while (step > kSmallestStep) {
      trial = positions - step * gradient;
      trial_energy = dirichlet_energy(trial, triangles, nullptr);
      if (trial_energy < energy) break;
      step *= 0.5;
    }
    if (!(trial_energy < energy)) break;  // no step lowers the energy: a minimum to rounding
    const bool settled = energy - trial_energy < options.tolerance * energy;
    positions = trial;
    energy = dirichlet_energy(positions, triangles, &gradient);
    if (settled) break;
    step *= 1.5;
  }
  return positions;
}

/// The least-squares similarity (no reflection) of `from` onto `to`, applied to `from`: with points
/// as complex numbers a, b about their centroids, the best z minimises sum |z a - b|^2.
Points2 fit_similarity(const Points2& from, const Eigen::Ref<const Points2>& to) {
  const Eigen::RowVector2d from_centre = from.colwise().mean(), to_centre = to.colwise().mean();
  std::complex<double> numerator = 0.0;
  double denominator = 0.0;
  for (Eigen::Index i = 0; i < from.rows(); ++i) {
    const std::complex<double> a(from(i, 0) - from_centre.x(), from(i, 1) - from_centre.y());
    const std::complex<double> b(to(i, 0) - to_centre.x(), to(i, 1) - to_centre.y());
    numerator += std::conj(a) * b;
    denominator += std::norm(a);
  }
  const std::complex<double> z = numerator / denominator;
  if (!(std::abs(z) > 0.0)) throw std::invalid_argument("the layout points all coincide: nothing to orient the relaxed layout by");
  Points2 fitted(from.rows(), 2);
  for (Eigen::Index i = 0; i < from.rows(); ++i) {
    const std::complex<double> p = z * std::complex<double>(from(i, 0) - from_centre.x(), from(i, 1) - from_centre.y());
    fitted.row(i) << p.real() + to_centre.x(), p.imag() + to_centre.y();
  }
  return fitted;
}

/// Twice the signed area the triangles cover in `points`: negative where the points draw them clockwise.
double doubled_signed_area(const Eigen::Ref<const Points2>& points, const Eigen::Ref<const Triangles>& triangles) {
  double area = 0.0;
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    const Eigen::RowVector2d a = points.row(triangles(t, 0));
    const Eigen::RowVector2d u = points.row(triangles(t, 1)) - a, v = points.row(triangles(t, 2)) - a;
    area += u.x() * v.y() - u.y() * v.x();
  }
  return area;
}

}  // namespace

Points2 relax_layout(const Eigen::Ref<const Points2>& points, const Eigen::Ref<const Triangles>& triangles,
                     const LayoutRelaxationOptions& options) {
  if (!points.allFinite()) throw std::invalid_argument("layout points hold a NaN or infinite coordinate");
  if (triangles.rows() == 0) throw std::invalid_argument("layout relaxation needs at least one triangle");
  const int n = static_cast<int>(points.rows());
  const std::vector<int> loop = disk_boundary(n, triangles);
  const double equilateral_area = std::sqrt(3.0) / 4.0;  // unit sides: the energy's minimum scale
  const Points2 start = tutte_embedding(n, triangles, loop, equilateral_area * static_cast<double>(triangles.rows()));
  Points2 relaxed = minimise_dirichlet(start, triangles, options);  // the triangles counter-clockwise
  // Points that draw the triangles clockwise get the mirror image, so that the fit keeps their winding.
  if (doubled_signed_area(points, triangles) < 0.0) relaxed.col(0) *= -1.0;
  return fit_similarity(relaxed, points);
}

}  // namespace shape_manifold
