#pragma once
/// @file bspline_path.h
/// Paths in the 2D domain (paper section 4.3.1): the interpolating cubic B-spline through the points
/// the artist clicks, the edits of the interface (add or delete the last point, move one, add one on
/// the curve) and the sampling of the curve into frames.

#include "shape_manifold/shape_layout.h"  // Points2, the point type of the 2D domain

#include <Eigen/Core>

#include <vector>

namespace shape_manifold {

/// How sample() places its samples along a path.
enum class PathSpacing {
  Parameter,  ///< equal steps of the curve parameter s: every segment gets the same share of samples
  ArcLength,  ///< equal steps of arc length: the samples move at constant speed along the curve
  /// equal steps of shape change (ShapeManifold::path_parameters, sequence_parameters; the whole mesh's
  /// turns and moves included): equal keyframe gaps give even motion; a curve alone does not know the shapes, so InterpolatingSpline refuses it
  ShapeChange,
};

/// Uniform cubic B-spline through the user's points p_0 .. p_{n-1} (paper eq. 4): its control points q
/// are solved so that the curve passes through every p_i.
///
/// Parameter: s in [0, segment_count()]; point p_i sits at s = i and segment i covers [i, i + 1] as
/// L_i(t) of eq. (4) with t = s - i, so the parameter counts keyframes, not distance. Open paths have
/// n - 1 segments and natural ends (second derivative 0 at p_0 and p_{n-1}: eq. 4's boundary
/// condition with d = 0, which the paper prints with a single dot); closed paths have n segments,
/// the last one running from p_{n-1} back to p_0, and are C2 everywhere, the seam included. One point gives a constant curve, two points of an
/// open path the straight segment between them traversed at constant speed.
///
/// Every edit re-solves the control points in O(n): a tridiagonal system (Thomas algorithm) for open
/// paths, a cyclic one (Sherman-Morrison on top of Thomas) for closed paths.
class InterpolatingSpline {
 public:
  /// Path through the rows of `points` (n x 2, any n >= 0), open unless `closed`.
  /// @throws std::invalid_argument if a coordinate is NaN or infinite (the message names the row).
  explicit InterpolatingSpline(const Eigen::Ref<const Points2>& points = Points2(0, 2), bool closed = false);

  /// The user's points p_0 .. p_{n-1}, n x 2.
  const Points2& points() const { return points_; }
  /// Whether the path runs from p_{n-1} back to p_0.
  bool closed() const { return closed_; }
  /// Opens or closes the path (re-solves the control points).
  void set_closed(bool closed);

  /// Number of user points n.
  int point_count() const { return static_cast<int>(points_.rows()); }
  /// Number of cubic segments: n - 1 for an open path, n for a closed one (0 without points).
  int segment_count() const;

  /// The control points q of eq. (4), (segment_count() + 3) x 2 (empty without points). Segment i is
  /// L_i(t) over rows i .. i + 3, so L_i(0) = p_i reads p_i = (q_i + 4 q_{i+1} + q_{i+2}) / 6: the
  /// paper's q_{i+1} is the Q_i of the textbook form p_i = (Q_{i-1} + 4 Q_i + Q_{i+1}) / 6.
  /// Open: rows 1 .. n are Q_0 .. Q_{n-1} with Q_0 = p_0 and Q_{n-1} = p_{n-1}; rows 0 and n + 1 are
  /// the phantom points q_0 = 2 q_1 - q_2 and q_{n+1} = 2 q_n - q_{n-1} that make both ends natural.
  /// Closed: rows 1 .. n are the n distinct Q_i; rows 0, n + 1 and n + 2 repeat rows n, 1 and 2 so
  /// that the segments across the seam read their four rows like every other segment.
  const Points2& control_points() const { return control_points_; }

  /// Appends p_n (the paper's "adding the last point").
  /// @throws std::invalid_argument if `point` is not finite.
  void append(const Eigen::Vector2d& point);
  /// Deletes the last point (the paper's "deleting the last point").
  /// @throws std::invalid_argument if the path has no points.
  void remove_last();
  /// Moves p_index to `point`.
  /// @throws std::invalid_argument if index is outside [0, n) or `point` is not finite.
  void move_point(int index, const Eigen::Vector2d& point);
  /// Adds the curve point evaluate(parameter) as a new user point between its neighbouring user points
  /// (the paper's "adding a new control point onto the generated curve") and returns its index,
  /// floor(parameter) + 1. The new curve interpolates the old points and the new one; elsewhere it
  /// changes by an amount that shrinks by about 2 - sqrt(3) = 0.27 per segment away from the new
  /// point (the decay of the inverse of eq. (4)'s tridiagonal matrix). A parameter at a user point adds
  /// nothing (the point is already there) and returns that point's index.
  /// @throws std::invalid_argument as evaluate().
  int insert_on_curve(double parameter);

  /// Parameter s of the curve point closest to `point` (the global minimum: every stationary point
  /// of the distance on every segment is found as a root of a quintic; ties go to the smaller s).
  /// @throws std::invalid_argument if the path has no points or `point` is not finite.
  double nearest_parameter(const Eigen::Vector2d& point) const;

  /// Curve point at s; exactly p_i at s = i (keyframes are reproduced bit for bit).
  /// @throws std::invalid_argument if the path has no points ("the path has no points") or s is not
  ///         a finite number in [0, segment_count()].
  Eigen::Vector2d evaluate(double parameter) const;
  /// d^order L / ds^order at s, order 1 .. 3. At an interior knot the segment starting there is used
  /// (first and second derivatives agree from both sides; the third jumps), at the end of an open
  /// path the last segment. A constant curve has derivative 0.
  /// @throws std::invalid_argument as evaluate(), or if order is outside 1 .. 3.
  Eigen::Vector2d derivative(double parameter, int order = 1) const;

  /// `count` curve points from the start of the path to its end, count x 2: open paths include both
  /// p_0 and p_{n-1} (count 1 gives p_0 alone); closed paths start at p_0 and stop one step short of
  /// it, so that the samples repeat cleanly when played in a loop. Equal steps of s or of arc length
  /// (see sample_parameters()).
  /// @throws std::invalid_argument if the path has no points or count < 1.
  Points2 sample(int count, PathSpacing spacing = PathSpacing::Parameter) const;
  /// The parameters of sample(count, spacing). ArcLength spacing inverts the arc length to about
  /// 1e-12 of length() (Newton steps safeguarded by bisection); a path of length 0 (all points equal)
  /// falls back to Parameter spacing.
  /// @throws std::invalid_argument as sample().
  std::vector<double> sample_parameters(int count, PathSpacing spacing) const;
  /// `frames_per_segment` equal parameter steps per segment, segment_count() * frames_per_segment
  /// rows (plus p_{n-1} at the end of an open path): every user point is exactly a sample, p_i at
  /// row i * frames_per_segment.
  /// @throws std::invalid_argument if the path has no points or frames_per_segment < 1.
  Points2 sample_per_segment(int frames_per_segment) const;

  /// Arc length of the whole path (adaptive Gauss-Legendre quadrature per segment, to about 1e-12
  /// relative), measured at every edit; 0 without points.
  double length() const { return cumulative_lengths_.empty() ? 0.0 : cumulative_lengths_.back(); }

 private:
  void solve();
  void measure_segments();
  void require_points() const;
  void require_parameter(double parameter) const;
  int segment_of(double parameter) const;
  Eigen::Matrix<double, 4, 2> segment_polynomial(int segment) const;
  double parameter_at_fraction_of_length(double fraction) const;

  Points2 points_;
  bool closed_ = false;
  Points2 control_points_;
  // Arc length from s = 0 to s = i for i = 0 .. segment_count().
  std::vector<double> cumulative_lengths_;
};

}  // namespace shape_manifold
