#include "shape_manifold/shape_layout.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace shape_manifold {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
/// The neighbours of each keyframe, nearest first.
using Neighbourhoods = std::vector<std::vector<int>>;

constexpr double kDuplicateTolerance = 1e-12;  // relative to the largest feature vector norm
constexpr double kCollapsedRatio = 1e-10;      // smaller over larger eigenvalue of a layout's 2D covariance
constexpr double kCoincidentDistance = 1e-9;   // relative to the RMS radius of a layout
constexpr double kIsotropyTolerance = 1e-8;    // relative eigenvalue gap below which there is no principal axis
constexpr double kSignTolerance = 1e-9;        // a coordinate this close to 0 has no sign to fix
constexpr double kGramFloor = 1e-100;          // absolute, so that an all-zero local Gram matrix stays solvable

void check_options(const LayoutOptions& options) {
  if (options.neighbours < 0) {
    throw std::invalid_argument("LayoutOptions.neighbours must be >= 0 (0: ceil(n / 2)), got " +
                                std::to_string(options.neighbours));
  }
  if (!(std::isfinite(options.regularization) && options.regularization >= 0.0)) {
    throw std::invalid_argument("LayoutOptions.regularization must be finite and >= 0, got " +
                                std::to_string(options.regularization));
  }
}

void check_features(const Eigen::Ref<const RowMatrix>& features) {
  if (features.rows() < 3) {
    throw std::invalid_argument("a layout needs at least 3 keyframes (rows of features), got " +
                                std::to_string(features.rows()));
  }
  require_finite(features, "features");
}

/// The features times a power of two (an exact scaling) that brings the largest magnitude into [1, 2),
/// so that squared distances neither overflow nor underflow. The normalised layout does not change.
RowMatrix rescaled(const Eigen::Ref<const RowMatrix>& features) {
  const double largest = features.size() > 0 ? features.cwiseAbs().maxCoeff() : 0.0;
  if (largest == 0.0) return features;
  // Clamped so that the factor itself stays finite for subnormal features.
  return features * std::ldexp(1.0, -std::max(std::ilogb(largest), -1000));
}

MatrixXd pairwise_distances(const RowMatrix& features) {
  const Eigen::Index n = features.rows();
  MatrixXd distances = MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      distances(i, j) = distances(j, i) = (features.row(i) - features.row(j)).norm();
    }
  }
  return distances;
}

void require_distinct(const MatrixXd& distances, const RowMatrix& features) {
  const double tolerance = kDuplicateTolerance * features.rowwise().norm().maxCoeff();
  for (Eigen::Index i = 0; i < distances.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < distances.rows(); ++j) {
      if (distances(i, j) <= tolerance) {
        throw std::invalid_argument("keyframes " + std::to_string(i) + " and " + std::to_string(j) +
                                    " have the same feature vector (within 1e-12 of the largest norm): no "
                                    "layout separates them; remove one of the two");
      }
    }
  }
}

/// k of LayoutOptions::neighbours, before any growth for connectivity; n >= 4.
int neighbour_count(const LayoutOptions& options, int n) {
  const int requested = options.neighbours == 0 ? (n + 1) / 2 : options.neighbours;
  // A 2D tangent space fits 3 points exactly: LTSA needs 4 per neighbourhood to align anything.
  const int fewest = options.method == LayoutMethod::LTSA ? 3 : 2;
  return std::min(std::max(requested, fewest), n - 1);
}

/// Every other keyframe of each keyframe, nearest first; equal distances in index order.
Neighbourhoods proximity_orders(const MatrixXd& distances) {
  const int n = static_cast<int>(distances.rows());
  Neighbourhoods orders(n);
  for (int i = 0; i < n; ++i) {
    std::vector<int>& order = orders[i];
    for (int j = 0; j < n; ++j) {
      if (j != i) order.push_back(j);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return distances(i, a) < distances(i, b); });
  }
  return orders;
}

/// Whether joining each keyframe to the first k of its proximity order (edges taken both ways)
/// connects all keyframes.
bool neighbour_graph_connected(const Neighbourhoods& orders, int k) {
  const int n = static_cast<int>(orders.size());
  std::vector<std::vector<int>> adjacent(n);
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < k; ++r) {
      adjacent[i].push_back(orders[i][r]);
      adjacent[orders[i][r]].push_back(i);
    }
  }
  std::vector<bool> reached(n, false);
  std::vector<int> frontier{0};
  reached[0] = true;
  int reached_count = 1;
  while (!frontier.empty()) {
    const int i = frontier.back();
    frontier.pop_back();
    for (int j : adjacent[i]) {
      if (!reached[j]) {
        reached[j] = true;
        ++reached_count;
        frontier.push_back(j);
      }
    }
  }
  return reached_count == n;
}

/// The k nearest neighbours of each keyframe, k grown until their graph is connected (k = n - 1 always is).
Neighbourhoods nearest_neighbours(const MatrixXd& distances, int k) {
  Neighbourhoods orders = proximity_orders(distances);
  while (!neighbour_graph_connected(orders, k)) ++k;
  for (std::vector<int>& order : orders) order.resize(k);
  return orders;
}

/// Eigenvalues (ascending) and eigenvectors of a symmetric n x n matrix restricted to the vectors
/// orthogonal to the constant one. Every embedding here wants exactly these: the constant vector is the
/// trivial null vector of the LLE and LTSA matrices, which carries no layout, and restricting -D/2 (D the
/// squared distances) to its complement is the double centring of classical MDS.
struct Eigenpairs {
  VectorXd values;
  MatrixXd vectors;  ///< n x (n - 1), orthonormal columns, each summing to 0
};

Eigenpairs eigenpairs_without_constant(const MatrixXd& symmetric) {
  const Eigen::Index n = symmetric.rows();
  const Eigen::HouseholderQR<MatrixXd> householder(MatrixXd::Ones(n, 1));
  const MatrixXd complement = MatrixXd(householder.householderQ()).rightCols(n - 1);
  const Eigen::SelfAdjointEigenSolver<MatrixXd> solver(complement.transpose() * symmetric * complement);
  if (!symmetric.allFinite() || solver.info() != Eigen::Success) {
    throw std::runtime_error("the eigen-decomposition of a " + std::to_string(n) + " x " + std::to_string(n) +
                             " layout matrix failed (a non-finite entry, or no convergence)");
  }
  return {solver.eigenvalues(), complement * solver.eigenvectors()};
}

/// The two least eigenvectors after the constant one: the embedding of LLE (eq. (2)) and LTSA.
Points2 bottom_coordinates(const MatrixXd& alignment) {
  return eigenpairs_without_constant(alignment).vectors.leftCols(2);
}

/// Classical MDS (Torgerson): the 2D points whose centred Gram matrix best fits these distances. With
/// the Euclidean distances of feature vectors this is their PCA.
Points2 classical_mds(const MatrixXd& distances) {
  const Eigenpairs pairs = eigenpairs_without_constant(-0.5 * distances.cwiseAbs2());
  const Eigen::Index largest = pairs.values.size() - 1;
  Points2 points(distances.rows(), 2);
  for (Eigen::Index axis = 0; axis < 2; ++axis) {
    // Non-Euclidean (geodesic) distances can give negative eigenvalues: such an axis has no extent.
    points.col(axis) = pairs.vectors.col(largest - axis) * std::sqrt(std::max(pairs.values(largest - axis), 0.0));
  }
  return points;
}

/// Weights of eq. (1): for keyframe `centre`, the affine combination of its neighbours that best
/// reconstructs it, from the local Gram matrix of the neighbours' differences to it (in terms of squared
/// distances: <a - c, b - c> = (|a - c|^2 + |b - c|^2 - |a - b|^2) / 2), regularised by a fraction of its trace.
VectorXd reconstruction_weights(const MatrixXd& squared, int centre, const std::vector<int>& neighbours,
                                double regularization) {
  const Eigen::Index k = static_cast<Eigen::Index>(neighbours.size());
  const VectorXd to_centre = squared(centre, neighbours).transpose();
  MatrixXd gram =
      0.5 * (to_centre.replicate(1, k) + to_centre.transpose().replicate(k, 1) - squared(neighbours, neighbours));
  gram.diagonal().array() += regularization * gram.trace() + kGramFloor;
  const Eigen::LDLT<MatrixXd> factor(gram);
  VectorXd weights = factor.solve(VectorXd::Ones(k));
  weights /= weights.sum();  // the constraint sum_j w_ij = 1 of eq. (1)
  if (factor.info() != Eigen::Success || !weights.allFinite()) {
    throw std::runtime_error("the LLE weights of keyframe " + std::to_string(centre) +
                             " could not be solved for; raise LayoutOptions.regularization");
  }
  return weights;
}

/// (I - W)^T (I - W), whose bottom eigenvectors minimise the embedding cost of eq. (2).
MatrixXd lle_matrix(const MatrixXd& squared, const Neighbourhoods& neighbours, double regularization) {
  const Eigen::Index n = squared.rows();
  MatrixXd residual = MatrixXd::Identity(n, n);  // I - W
  for (int i = 0; i < n; ++i) {
    const VectorXd weights = reconstruction_weights(squared, i, neighbours[i], regularization);
    for (std::size_t j = 0; j < neighbours[i].size(); ++j) residual(i, neighbours[i][j]) -= weights(j);
  }
  return residual.transpose() * residual;
}

/// LTSA's alignment matrix (Zhang and Zha 2002): over each neighbourhood (the keyframe and its
/// neighbours), I - G G^T with G = [1 / sqrt(k + 1), orthonormal coordinates of the neighbourhood in its
/// best-fitting 2D tangent plane]; the bottom eigenvectors align the tangent coordinates globally.
MatrixXd tangent_alignment(const MatrixXd& squared, const Neighbourhoods& neighbours) {
  const Eigen::Index n = squared.rows();
  MatrixXd alignment = MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    std::vector<int> patch{i};
    patch.insert(patch.end(), neighbours[i].begin(), neighbours[i].end());
    const Eigen::Index size = static_cast<Eigen::Index>(patch.size());
    // Local PCA: the top eigenvectors of the patch's centred Gram matrix.
    const Eigenpairs local = eigenpairs_without_constant(-0.5 * squared(patch, patch));
    MatrixXd basis(size, 3);
    basis.col(0).setConstant(1.0 / std::sqrt(static_cast<double>(size)));
    basis.rightCols(2) = local.vectors.rightCols(2);
    alignment(patch, patch) += MatrixXd::Identity(size, size) - basis * basis.transpose();
  }
  return alignment;
}

/// Shortest paths in the neighbour graph, edges weighted by distance (Floyd-Warshall; n is small).
MatrixXd graph_distances(const MatrixXd& distances, const Neighbourhoods& neighbours) {
  const Eigen::Index n = distances.rows();
  MatrixXd paths = MatrixXd::Constant(n, n, std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    paths(i, i) = 0.0;
    for (int j : neighbours[i]) paths(i, j) = paths(j, i) = distances(i, j);
  }
  for (Eigen::Index via = 0; via < n; ++via) {
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) paths(i, j) = std::min(paths(i, j), paths(i, via) + paths(via, j));
    }
  }
  return paths;
}

/// The method's own embedding of n >= 4 keyframes, not yet normalised.
Points2 embedding(const MatrixXd& distances, const LayoutOptions& options) {
  const int n = static_cast<int>(distances.rows());
  const Neighbourhoods neighbours = nearest_neighbours(distances, neighbour_count(options, n));
  const MatrixXd squared = distances.cwiseAbs2();
  switch (options.method) {
    case LayoutMethod::LLE:
      return bottom_coordinates(lle_matrix(squared, neighbours, options.regularization));
    case LayoutMethod::Isomap:
      return classical_mds(graph_distances(distances, neighbours));
    case LayoutMethod::LTSA:
      return bottom_coordinates(tangent_alignment(squared, neighbours));
    case LayoutMethod::Sequence:  // placed by sequence_points(), never embedded
      break;
  }
  throw std::invalid_argument("LayoutOptions.method is not a LayoutMethod");
}

Eigen::Matrix2d covariance(const Points2& points) {
  const Points2 centred = points.rowwise() - points.colwise().mean();
  return centred.transpose() * centred / static_cast<double>(points.rows());
}

/// Whether the points have extent in two directions: the smaller eigenvalue of their covariance is not
/// negligible against the larger. (Points on a line or all coincident have none.)
bool spans_plane(const Points2& points) {
  const Eigen::Vector2d variances = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance(points)).eigenvalues();
  return variances(0) > kCollapsedRatio * variances(1);
}

/// Angle of the axis to rotate onto x: the principal axis of centred points with covariance
/// `covariance`, or, where there is none, the direction of the lowest-index point away from the origin.
double axis_angle(const Points2& centred, const Eigen::Matrix2d& covariance) {
  const double gap = std::hypot(covariance(0, 0) - covariance(1, 1), 2.0 * covariance(0, 1));
  if (gap > kIsotropyTolerance * covariance.trace()) {
    return 0.5 * std::atan2(2.0 * covariance(0, 1), covariance(0, 0) - covariance(1, 1));
  }
  const double radius = std::sqrt(covariance.trace());
  Eigen::Index i = 0;
  while (centred.row(i).norm() <= kSignTolerance * radius) ++i;  // the RMS radius guarantees such a point
  return std::atan2(centred(i, 1), centred(i, 0));
}

/// Reflects the normalised points so that keyframe 0 has x <= 0 and the first point off the x axis has y > 0.
void fix_reflection(Points2& points) {
  if (points(0, 0) > 0.0) points.col(0) *= -1.0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    if (std::abs(points(i, 1)) > kSignTolerance) {
      if (points(i, 1) < 0.0) points.col(1) *= -1.0;
      return;
    }
  }
}

/// The points centred, rotated, scaled and reflected as compute_layout() documents; they must span a plane.
Points2 normalised(Points2 points) {
  const Eigen::Matrix2d spread = covariance(points);
  points.rowwise() -= points.colwise().mean();
  const double angle = axis_angle(points, spread);
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix2d rotation;  // by -angle, acting on row vectors
  rotation << c, -s, s, c;
  points = points * rotation / std::sqrt(spread.trace());
  fix_reflection(points);
  return points;
}

/// The first pair of normalised points closer than kCoincidentDistance, if any: such a layout cannot
/// be triangulated.
std::optional<std::pair<Eigen::Index, Eigen::Index>> coincident_pair(const Points2& points) {
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < points.rows(); ++j) {
      if ((points.row(i) - points.row(j)).norm() < kCoincidentDistance) return std::make_pair(i, j);
    }
  }
  return std::nullopt;
}

/// The Sequence method's points (see compute_layout()).
Points2 sequence_points(Eigen::Index n, std::vector<int> order, bool closed) {
  if (order.empty()) {
    for (int i = 0; i < n; ++i) order.push_back(i);
  }
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  for (int key : order) {
    if (key < 0 || key >= n || seen[static_cast<std::size_t>(key)] || static_cast<Eigen::Index>(order.size()) != n) {
      throw std::invalid_argument("a Sequence layout needs an order listing each of the " + std::to_string(n) +
                                  " keyframes exactly once (a key visited twice or not at all has no single place)");
    }
    seen[static_cast<std::size_t>(key)] = true;
  }
  constexpr double kPi = 3.14159265358979323846;
  const double step = closed ? 2.0 * kPi / static_cast<double>(n) : 1.5 * kPi / static_cast<double>(n - 1);
  Points2 points(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double angle = step * static_cast<double>(i);
    points.row(order[static_cast<std::size_t>(i)]) << std::cos(angle), std::sin(angle);
  }
  points.rowwise() -= points.colwise().mean();
  return points;
}

}  // namespace

Points2 compute_layout(const Eigen::Ref<const RowMatrix>& features, const LayoutOptions& options) {
  check_options(options);
  check_features(features);
  const RowMatrix scaled = rescaled(features);
  const MatrixXd distances = pairwise_distances(scaled);
  require_distinct(distances, scaled);
  if (options.method == LayoutMethod::Sequence) return sequence_points(features.rows(), options.order, options.closed);
  // PCA of the features: the fallback, and the test of whether any layout can be triangulated. (The
  // whitened LLE and LTSA embeddings never lie on a line, even for keyframes that do.)
  const Points2 principal = classical_mds(distances);
  if (!spans_plane(principal)) {
    throw std::invalid_argument("keyframes lie on a line in shape space (their feature vectors vary along a single "
                                "direction): no 2D layout separates them into triangles; give their 2D positions "
                                "explicitly");
  }
  // With n = 3 the whitened LLE and LTSA embeddings are an equilateral triangle whatever the keyframes,
  // and Isomap's graph is complete: MDS, exact for three points, is what they all reduce to.
  if (features.rows() > 3) {
    const Points2 embedded = embedding(distances, options);
    if (spans_plane(embedded)) {
      Points2 layout = normalised(embedded);
      if (!coincident_pair(layout)) return layout;
    }
  }
  // The embedding collapsed: PCA keeps the two main directions in which the keyframes vary.
  Points2 fallback = normalised(principal);
  if (const auto pair = coincident_pair(fallback)) {
    throw std::invalid_argument("keyframes " + std::to_string(pair->first) + " and " + std::to_string(pair->second) +
                                " get the same 2D position: they differ only in directions that no 2D layout of "
                                "the set keeps; give their 2D positions explicitly");
  }
  return fallback;
}

}  // namespace shape_manifold
