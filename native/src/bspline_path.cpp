#include "shape_manifold/bspline_path.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace shape_manifold {
namespace {

/// Coefficients of t^0 .. t^3 (rows) of one segment L_i(t), x and y in the columns.
using SegmentPolynomial = Eigen::Matrix<double, 4, 2>;

// Quadrature error allowed per segment, relative to the segment's largest possible speed (an upper
// bound of its length), so that it stays far below the 1e-9 of the length the samples need.
constexpr double kQuadratureTolerance = 1e-13;
// Deep enough to resolve a cusp (zero speed), where |L'| has a kink that Gauss-Legendre cannot fit.
constexpr int kMaxQuadratureDepth = 40;
// Residual of the arc-length inversion, relative to the length of the whole path.
constexpr double kInversionTolerance = 1e-12;
constexpr int kMaxInversionSteps = 100;
// Halvings of [0, 1] that reach below the spacing of doubles near 1.
constexpr int kBisectionSteps = 64;

std::string number_text(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// Beyond this, squared lengths and the arc-length quadrature overflow double precision (a path may
// reach farther than the poses and domain points of kLargestCoordinate, mesh_features.h).
constexpr double kLargestPathCoordinate = 1e100;

void require_computable(const Eigen::Vector2d& point, const std::string& what) {
  if (point.cwiseAbs().maxCoeff() > kLargestPathCoordinate) {
    throw std::invalid_argument(what + " (" + number_text(point.x()) + ", " + number_text(point.y()) +
                                ") is too large to compute with (|coordinate| above 1e100)");
  }
}

void require_finite_point(const Eigen::Vector2d& point, const char* what) {
  if (!point.allFinite()) {
    throw std::invalid_argument(std::string(what) + " (" + number_text(point.x()) + ", " + number_text(point.y()) +
                                ") is not finite");
  }
  require_computable(point, what);
}

void require_finite_rows(const Points2& points) {
  for (Eigen::Index row = 0; row < points.rows(); ++row) {
    if (!points.row(row).allFinite()) {
      throw std::invalid_argument("points row " + std::to_string(row) + " holds a NaN or infinite coordinate");
    }
    require_computable(points.row(row).transpose(), "points row " + std::to_string(row));
  }
}

void require_at_least_one(int value, const char* name) {
  if (value < 1) throw std::invalid_argument(std::string(name) + " " + std::to_string(value) + " must be at least 1");
}

// d^order / dt^order of the segment at t (order 0 is the point itself), by Horner's rule over the
// differentiated coefficients k! / (k - order)! a_k.
Eigen::Vector2d polynomial_derivative(const SegmentPolynomial& polynomial, double t, int order) {
  Eigen::RowVector2d value = Eigen::RowVector2d::Zero();
  for (int k = 3; k >= order; --k) {
    double falling_factorial = 1.0;
    for (int j = 0; j < order; ++j) falling_factorial *= k - j;
    value = value * t + falling_factorial * polynomial.row(k);
  }
  return value.transpose();
}

// Solves T x = rhs for every column of rhs, T tridiagonal with `diagonal` and 1 on both off-diagonals
// (Thomas algorithm). No pivoting is needed: every T built here is strictly diagonally dominant.
Eigen::MatrixXd solve_unit_tridiagonal(std::vector<double> diagonal, Eigen::MatrixXd rhs) {
  const Eigen::Index size = rhs.rows();
  for (Eigen::Index j = 1; j < size; ++j) {
    const double factor = 1.0 / diagonal[j - 1];
    diagonal[j] -= factor;
    rhs.row(j) -= factor * rhs.row(j - 1);
  }
  rhs.row(size - 1) /= diagonal[size - 1];
  for (Eigen::Index j = size - 2; j >= 0; --j) rhs.row(j) = (rhs.row(j) - rhs.row(j + 1)) / diagonal[j];
  return rhs;
}

// Solves the periodic eq. (4), Q_{i-1} + 4 Q_i + Q_{i+1} = rhs_i with indices modulo n (n >= 2): the
// cyclic matrix A is T + u v^T with u = (g, 0 .. 0, 1) and v = (1, 0 .. 0, 1 / g), which moves both
// corner entries onto T's first and last diagonal entries; Sherman-Morrison then needs two
// tridiagonal solves, done together as three right-hand columns.
Points2 solve_cyclic(const Points2& rhs) {
  const Eigen::Index size = rhs.rows();
  const double gamma = -4.0;  // -A_00, which keeps T diagonally dominant
  std::vector<double> diagonal(static_cast<std::size_t>(size), 4.0);
  diagonal.front() -= gamma;
  diagonal.back() -= 1.0 / gamma;
  Eigen::MatrixXd columns = Eigen::MatrixXd::Zero(size, 3);
  columns.leftCols<2>() = rhs;
  columns(0, 2) = gamma;
  columns(size - 1, 2) = 1.0;
  const Eigen::MatrixXd solved = solve_unit_tridiagonal(std::move(diagonal), std::move(columns));
  const Eigen::MatrixXd y = solved.leftCols<2>();
  const Eigen::VectorXd z = solved.col(2);
  const Eigen::RowVector2d v_dot_y = y.row(0) + y.row(size - 1) / gamma;
  const double v_dot_z = z(0) + z(size - 1) / gamma;
  return y - z * (v_dot_y / (1.0 + v_dot_z));
}

// Eq. (4) with L_i(0) = p_i gives q_i + 4 q_{i+1} + q_{i+2} = 6 p_i for i = 0 .. n-1 (the last one is
// L_{n-2}(1) = p_{n-1}). Natural ends, q_0 - 2 q_1 + q_2 = 0 and q_{n-1} - 2 q_n + q_{n+1} = 0, turn
// the first and last equations into q_1 = p_0 and q_n = p_{n-1}, leaving a tridiagonal system for
// q_2 .. q_{n-1}. Returns the n + 2 rows q_0 .. q_{n+1}.
Points2 open_control_points(const Points2& points) {
  const Eigen::Index n = points.rows();
  if (n == 1) return points.replicate(3, 1);
  Points2 control(n + 2, 2);
  control.row(1) = points.row(0);
  control.row(n) = points.row(n - 1);
  if (n >= 3) {
    Eigen::MatrixXd rhs = 6.0 * points.middleRows(1, n - 2);
    rhs.row(0) -= points.row(0);
    rhs.row(n - 3) -= points.row(n - 1);
    control.middleRows(2, n - 2) = solve_unit_tridiagonal(std::vector<double>(n - 2, 4.0), std::move(rhs));
  }
  control.row(0) = 2.0 * control.row(1) - control.row(2);
  control.row(n + 1) = 2.0 * control.row(n) - control.row(n - 1);
  return control;
}

// Eq. (4) around the loop, Q_{i-1} + 4 Q_i + Q_{i+1} = 6 p_i with indices modulo n. Returns the n + 3
// rows with the wrap-around copies described at InterpolatingSpline::control_points().
Points2 closed_control_points(const Points2& points) {
  const Eigen::Index n = points.rows();
  const Points2 distinct = n == 1 ? points : solve_cyclic(6.0 * points);
  Points2 control(n + 3, 2);
  control.row(0) = distinct.row(n - 1);
  control.middleRows(1, n) = distinct;
  control.row(n + 1) = distinct.row(0);
  control.row(n + 2) = distinct.row(1 % n);
  return control;
}

// 5-point Gauss-Legendre rule on [a, b], exact for polynomials up to degree 9.
template <typename Function>
double gauss_legendre(const Function& f, double a, double b) {
  static constexpr double kNodes[] = {0.0, 0.5384693101056831, 0.9061798459386640};
  static constexpr double kWeights[] = {0.5688888888888889, 0.4786286704993665, 0.2369268850561891};
  const double middle = 0.5 * (a + b), half = 0.5 * (b - a);
  double sum = kWeights[0] * f(middle);
  for (int k = 1; k < 3; ++k) sum += kWeights[k] * (f(middle - half * kNodes[k]) + f(middle + half * kNodes[k]));
  return half * sum;
}

// Integral of f over [a, b] given the rule's value `whole` there: halves the interval until the two
// halves agree with the whole to `tolerance`.
template <typename Function>
double adaptive_integral(const Function& f, double a, double b, double whole, double tolerance, int depth) {
  const double middle = 0.5 * (a + b);
  const double left = gauss_legendre(f, a, middle), right = gauss_legendre(f, middle, b);
  if (depth == 0 || std::abs(left + right - whole) <= tolerance) return left + right;
  return adaptive_integral(f, a, middle, left, 0.5 * tolerance, depth - 1) +
         adaptive_integral(f, middle, b, right, 0.5 * tolerance, depth - 1);
}

// Arc length of a segment from t = 0 to t_end, the integral of its speed |L'(t)|.
double arc_length(const SegmentPolynomial& polynomial, double t_end) {
  const double speed_bound = polynomial.row(1).norm() + 2.0 * polynomial.row(2).norm() + 3.0 * polynomial.row(3).norm();
  if (speed_bound == 0.0 || t_end <= 0.0) return 0.0;
  const auto speed = [&polynomial](double t) { return polynomial_derivative(polynomial, t, 1).norm(); };
  return adaptive_integral(speed, 0.0, t_end, gauss_legendre(speed, 0.0, t_end), kQuadratureTolerance * speed_bound,
                           kMaxQuadratureDepth);
}

double polynomial_value(const std::vector<double>& coefficients, double t) {
  double value = 0.0;
  for (auto c = coefficients.rbegin(); c != coefficients.rend(); ++c) value = value * t + *c;
  return value;
}

// The root inside [low, high] of a polynomial whose sign differs at the two ends, by bisection.
double bisect(const std::vector<double>& coefficients, double low, double high) {
  const bool low_negative = polynomial_value(coefficients, low) < 0.0;
  for (int step = 0; step < kBisectionSteps; ++step) {
    const double middle = 0.5 * (low + high);
    if (middle <= low || middle >= high) break;
    ((polynomial_value(coefficients, middle) < 0.0) == low_negative ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

// Every point of [0, 1] where the polynomial changes sign. Between consecutive sign changes of its
// derivative the polynomial is monotonic, so each such piece holds at most one sign change, which
// bisection finds; the pieces come from the same search on the derivative.
std::vector<double> sign_changes_in_unit_interval(const std::vector<double>& coefficients) {
  if (coefficients.size() < 2) return {};
  std::vector<double> derivative(coefficients.size() - 1);
  for (std::size_t k = 0; k < derivative.size(); ++k) derivative[k] = static_cast<double>(k + 1) * coefficients[k + 1];
  std::vector<double> breaks = sign_changes_in_unit_interval(derivative);
  breaks.insert(breaks.begin(), 0.0);
  breaks.push_back(1.0);
  std::vector<double> roots;
  for (std::size_t piece = 0; piece + 1 < breaks.size(); ++piece) {
    const double low = breaks[piece], high = breaks[piece + 1];
    if ((polynomial_value(coefficients, low) < 0.0) != (polynomial_value(coefficients, high) < 0.0)) {
      roots.push_back(bisect(coefficients, low, high));
    }
  }
  return roots;
}

// Parameters t in [0, 1] where the distance from `point` to the segment is stationary: the roots of
// the quintic (L(t) - point) . L'(t).
std::vector<double> stationary_parameters(const SegmentPolynomial& polynomial, const Eigen::Vector2d& point) {
  SegmentPolynomial offset = polynomial;
  offset.row(0) -= point.transpose();
  std::vector<double> quintic(6, 0.0);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) quintic[i + j] += (j + 1) * offset.row(i).dot(polynomial.row(j + 1));
  }
  return sign_changes_in_unit_interval(quintic);
}

}  // namespace

InterpolatingSpline::InterpolatingSpline(const Eigen::Ref<const Points2>& points, bool closed)
    : points_(points), closed_(closed) {
  require_finite_rows(points_);
  solve();
}

void InterpolatingSpline::set_closed(bool closed) {
  closed_ = closed;
  solve();
}

int InterpolatingSpline::segment_count() const {
  if (point_count() == 0) return 0;
  return closed_ ? point_count() : point_count() - 1;
}

void InterpolatingSpline::append(const Eigen::Vector2d& point) {
  require_finite_point(point, "point");
  points_.conservativeResize(point_count() + 1, Eigen::NoChange);
  points_.row(point_count() - 1) = point.transpose();
  solve();
}

void InterpolatingSpline::remove_last() {
  require_points();
  points_.conservativeResize(point_count() - 1, Eigen::NoChange);
  solve();
}

void InterpolatingSpline::move_point(int index, const Eigen::Vector2d& point) {
  if (index < 0 || index >= point_count()) {
    throw std::invalid_argument("point index " + std::to_string(index) + " is outside [0, " +
                                std::to_string(point_count()) + ")");
  }
  require_finite_point(point, "point");
  points_.row(index) = point.transpose();
  solve();
}

int InterpolatingSpline::insert_on_curve(double parameter) {
  require_parameter(parameter);
  if (parameter == std::floor(parameter)) return static_cast<int>(parameter) % point_count();
  const int index = static_cast<int>(std::floor(parameter)) + 1;
  const int after = point_count() - index;
  Points2 points(point_count() + 1, 2);
  points.topRows(index) = points_.topRows(index);
  points.row(index) = evaluate(parameter).transpose();
  points.bottomRows(after) = points_.bottomRows(after);
  points_ = std::move(points);
  solve();
  return index;
}

double InterpolatingSpline::nearest_parameter(const Eigen::Vector2d& point) const {
  require_points();
  require_finite_point(point, "point");
  double best_parameter = 0.0;
  double best_distance = (points_.row(0).transpose() - point).squaredNorm();
  for (int segment = 0; segment < segment_count(); ++segment) {
    const SegmentPolynomial polynomial = segment_polynomial(segment);
    std::vector<double> candidates = stationary_parameters(polynomial, point);
    candidates.push_back(1.0);  // t = 0 is the previous segment's t = 1 (or s = 0, already counted)
    for (double t : candidates) {
      const double parameter = segment + t;
      const double distance = (evaluate(parameter) - point).squaredNorm();  // exact at user points
      if (distance < best_distance) {
        best_distance = distance;
        best_parameter = parameter;
      }
    }
  }
  return best_parameter;
}

Eigen::Vector2d InterpolatingSpline::evaluate(double parameter) const {
  require_parameter(parameter);
  // The user's keyframes exactly, rather than eq. (4)'s (q_i + 4 q_{i+1} + q_{i+2}) / 6 up to rounding.
  if (parameter == std::floor(parameter)) return points_.row(static_cast<int>(parameter) % point_count()).transpose();
  const int segment = segment_of(parameter);
  return polynomial_derivative(segment_polynomial(segment), parameter - segment, 0);
}

Eigen::Vector2d InterpolatingSpline::derivative(double parameter, int order) const {
  require_parameter(parameter);
  if (order < 1 || order > 3) {
    throw std::invalid_argument("derivative order " + std::to_string(order) + " is outside 1 .. 3");
  }
  if (segment_count() == 0) return Eigen::Vector2d::Zero();
  const int segment = segment_of(parameter);
  return polynomial_derivative(segment_polynomial(segment), parameter - segment, order);
}

Points2 InterpolatingSpline::sample(int count, PathSpacing spacing) const {
  const std::vector<double> parameters = sample_parameters(count, spacing);
  Points2 samples(count, 2);
  for (int k = 0; k < count; ++k) samples.row(k) = evaluate(parameters[k]).transpose();
  return samples;
}

std::vector<double> InterpolatingSpline::sample_parameters(int count, PathSpacing spacing) const {
  require_points();
  require_at_least_one(count, "sample count");
  if (spacing == PathSpacing::ShapeChange) {
    throw std::invalid_argument("ShapeChange spacing needs the keyframes' shapes: use ShapeManifold.path_parameters()");
  }
  // A closed path's end is its start again, so its loop is divided into `count` steps, not count - 1.
  const int steps = closed_ ? count : std::max(count - 1, 1);
  const bool by_length = spacing == PathSpacing::ArcLength && length() > 0.0;
  std::vector<double> parameters(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    // k * segments is an exact integer, so parameters at user points come out exact.
    parameters[k] = by_length ? parameter_at_fraction_of_length(static_cast<double>(k) / steps)
                              : static_cast<double>(k) * segment_count() / steps;
  }
  return parameters;
}

Points2 InterpolatingSpline::sample_per_segment(int frames_per_segment) const {
  require_points();
  require_at_least_one(frames_per_segment, "frames_per_segment");
  const int rows = segment_count() * frames_per_segment + (closed_ ? 0 : 1);
  Points2 samples(rows, 2);
  for (int row = 0; row < rows; ++row) {
    const int segment = row / frames_per_segment, frame = row % frames_per_segment;
    const double parameter = segment + static_cast<double>(frame) / frames_per_segment;
    samples.row(row) = evaluate(parameter).transpose();
  }
  return samples;
}

void InterpolatingSpline::solve() {
  cumulative_lengths_.clear();
  if (point_count() == 0) {
    control_points_.resize(0, 2);
    return;
  }
  // Eq. (4) commutes with translations; solving for offsets from p_0 keeps coincident points exactly
  // coincident (a path of length 0, not of rounding noise) and keeps precision far from the origin.
  const Eigen::RowVector2d origin = points_.row(0);
  const Points2 offsets = points_.rowwise() - origin;
  control_points_ = closed_ ? closed_control_points(offsets) : open_control_points(offsets);
  control_points_.rowwise() += origin;
  measure_segments();
}

void InterpolatingSpline::measure_segments() {
  cumulative_lengths_.assign(1, 0.0);
  for (int segment = 0; segment < segment_count(); ++segment) {
    cumulative_lengths_.push_back(cumulative_lengths_.back() + arc_length(segment_polynomial(segment), 1.0));
  }
}

void InterpolatingSpline::require_points() const {
  if (point_count() == 0) throw std::invalid_argument("the path has no points");
}

void InterpolatingSpline::require_parameter(double parameter) const {
  require_points();
  if (!(parameter >= 0.0 && parameter <= segment_count())) {  // also refuses NaN
    throw std::invalid_argument("parameter " + number_text(parameter) + " is outside [0, " +
                                std::to_string(segment_count()) + "]");
  }
}

int InterpolatingSpline::segment_of(double parameter) const {
  return std::min(static_cast<int>(parameter), segment_count() - 1);
}

// Eq. (4) regrouped by powers of t, written with differences of control points so that equal control
// points give exactly a constant.
SegmentPolynomial InterpolatingSpline::segment_polynomial(int segment) const {
  const auto q = control_points_.middleRows<4>(segment);
  SegmentPolynomial polynomial;
  polynomial.row(0) = (q.row(0) + 4.0 * q.row(1) + q.row(2)) / 6.0;
  polynomial.row(1) = (q.row(2) - q.row(0)) / 2.0;
  polynomial.row(2) = ((q.row(0) - q.row(1)) + (q.row(2) - q.row(1))) / 2.0;
  polynomial.row(3) = ((q.row(3) - q.row(0)) + 3.0 * (q.row(1) - q.row(2))) / 6.0;
  return polynomial;
}

// Parameter where the arc length from s = 0 reaches `fraction` of length(): the segment from the
// cumulative lengths, then Newton's method on t (the slope is the speed) kept inside a shrinking
// bisection bracket, which also covers steps at zero speed.
double InterpolatingSpline::parameter_at_fraction_of_length(double fraction) const {
  if (fraction <= 0.0) return 0.0;
  if (fraction >= 1.0) return segment_count();
  const double target = fraction * length();
  const auto above = std::upper_bound(cumulative_lengths_.begin(), cumulative_lengths_.end(), target);
  const int segment = std::min(static_cast<int>(above - cumulative_lengths_.begin()) - 1, segment_count() - 1);
  const SegmentPolynomial polynomial = segment_polynomial(segment);
  const double local_target = target - cumulative_lengths_[segment];
  const double segment_length = cumulative_lengths_[segment + 1] - cumulative_lengths_[segment];
  double low = 0.0, high = 1.0;
  // Rounding can put a target at the very end, on a last segment of length 0.
  double t = segment_length > 0.0 ? std::clamp(local_target / segment_length, 0.0, 1.0) : 0.0;
  for (int step = 0; step < kMaxInversionSteps; ++step) {
    const double residual = arc_length(polynomial, t) - local_target;
    if (std::abs(residual) <= kInversionTolerance * length()) break;
    (residual < 0.0 ? low : high) = t;
    const double speed = polynomial_derivative(polynomial, t, 1).norm();
    const double newton = speed > 0.0 ? t - residual / speed : low;
    t = newton > low && newton < high ? newton : 0.5 * (low + high);
  }
  return segment + t;
}

}  // namespace shape_manifold
