#include "shape_manifold/bspline_path.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace shape_manifold::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

Points2 random_points(int count, unsigned seed) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  Points2 points(count, 2);
  for (int i = 0; i < count; ++i) points.row(i) << coordinate(generator), coordinate(generator);
  return points;
}

// Points left to right with random heights: a path without cusps or self-intersections.
Points2 wavy_points(int count, unsigned seed) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<double> height(-0.5, 0.5);
  Points2 points(count, 2);
  for (int i = 0; i < count; ++i) points.row(i) << i, height(generator);
  return points;
}

// `count` points around a circle of radius 2 at uneven angular steps.
Points2 loop_points(int count) {
  Points2 points(count, 2);
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * kPi * (i + 0.05 * std::sin(3.0 * i)) / count;
    points.row(i) << 2.0 * std::cos(angle), 2.0 * std::sin(angle);
  }
  return points;
}

Eigen::Vector2d row(const Points2& points, int i) { return points.row(i).transpose(); }

// Weights of q_i .. q_{i+3} in d^order L_i / dt^order at t, written out from the basis functions of
// eq. (4) independently of the implementation's monomial form.
std::array<double, 4> basis(double t, int order) {
  switch (order) {
    case 0:
      return {(1 - 3 * t + 3 * t * t - t * t * t) / 6, (4 - 6 * t * t + 3 * t * t * t) / 6,
              (1 + 3 * t + 3 * t * t - 3 * t * t * t) / 6, t * t * t / 6};
    case 1:
      return {(-3 + 6 * t - 3 * t * t) / 6, (-12 * t + 9 * t * t) / 6, (3 + 6 * t - 9 * t * t) / 6, 3 * t * t / 6};
    default:
      return {(6 - 6 * t) / 6, (-12 + 18 * t) / 6, (6 - 18 * t) / 6, 6 * t / 6};
  }
}

// d^order L_segment / dt^order at t from the control points through eq. (4).
Eigen::Vector2d equation_four(const InterpolatingSpline& spline, int segment, double t, int order) {
  const std::array<double, 4> weights = basis(t, order);
  Eigen::Vector2d value = Eigen::Vector2d::Zero();
  for (int k = 0; k < 4; ++k) value += weights[k] * row(spline.control_points(), segment + k);
  return value;
}

// Arc length from s = 0 to s = parameter by composite Simpson with `steps` intervals per segment.
double simpson_arc_length(const InterpolatingSpline& spline, double parameter, int steps = 2000) {
  double total = 0.0;
  for (int segment = 0; segment < spline.segment_count() && segment < parameter; ++segment) {
    const double end = std::min(1.0, parameter - segment), h = end / steps;
    const auto speed = [&](double t) { return equation_four(spline, segment, t, 1).norm(); };
    double sum = speed(0.0) + speed(end);
    for (int k = 1; k < steps; ++k) sum += (k % 2 ? 4.0 : 2.0) * speed(k * h);
    total += sum * h / 3.0;
  }
  return total;
}

std::string invalid_argument_message(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "(no std::invalid_argument)";
}

// Every open and closed spline through random point sets of 1 .. 12 points, three seeds each.
template <typename Check>
void for_random_splines(const Check& check) {
  for (bool closed : {false, true}) {
    for (int count = 1; count <= 12; ++count) {
      for (unsigned seed = 1; seed <= 3; ++seed) {
        SCOPED_TRACE(std::string(closed ? "closed, " : "open, ") + std::to_string(count) + " points, seed " +
                     std::to_string(seed));
        check(InterpolatingSpline(random_points(count, 100 * count + seed), closed));
      }
    }
  }
}

TEST(InterpolatingSpline, PassesThroughEveryPoint) {
  for_random_splines([](const InterpolatingSpline& spline) {
    const int n = spline.point_count();
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(spline.evaluate(i), row(spline.points(), i));  // keyframes bit for bit
      const int segment = std::min(i, spline.segment_count() - 1);
      if (segment < 0) continue;  // one open point: no segment
      const double t = i - segment;
      EXPECT_LT((equation_four(spline, segment, t, 0) - row(spline.points(), i)).norm(), 1e-12);
      if (i + 1e-9 <= spline.segment_count()) {
        EXPECT_LT((spline.evaluate(i + 1e-9) - row(spline.points(), i)).norm(), 1e-7);  // no jump at the knot
      }
    }
  });
}

TEST(InterpolatingSpline, ControlPointsSolveEquationFour) {
  for_random_splines([](const InterpolatingSpline& spline) {
    const int n = spline.point_count();
    const Points2& q = spline.control_points();
    ASSERT_EQ(q.rows(), spline.segment_count() + 3);
    // L_i(0) = p_i: p_i = (q_i + 4 q_{i+1} + q_{i+2}) / 6, i.e. (Q_{i-1} + 4 Q_i + Q_{i+1}) / 6 with Q_i = q_{i+1}.
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d combination = (row(q, i) + 4.0 * row(q, i + 1) + row(q, i + 2)) / 6.0;
      EXPECT_LT((combination - row(spline.points(), i)).norm(), 1e-12) << "point " << i;
    }
    if (spline.closed()) {  // the wrap-around rows repeat the distinct ones
      EXPECT_EQ(row(q, 0), row(q, n));
      EXPECT_EQ(row(q, n + 1), row(q, 1));
      EXPECT_EQ(row(q, n + 2), row(q, 2));
    } else {  // natural ends make the end control points the end user points
      EXPECT_LT((row(q, 1) - row(spline.points(), 0)).norm(), 1e-12);
      EXPECT_LT((row(q, n) - row(spline.points(), n - 1)).norm(), 1e-12);
    }
  });
}

TEST(InterpolatingSpline, OpenEndsAreNatural) {
  for_random_splines([](const InterpolatingSpline& spline) {
    if (spline.closed() || spline.segment_count() == 0) return;
    EXPECT_LT(spline.derivative(0.0, 2).norm(), 1e-11);
    EXPECT_LT(spline.derivative(spline.segment_count(), 2).norm(), 1e-11);
  });
}

TEST(InterpolatingSpline, FirstAndSecondDerivativesAreContinuousAtKnots) {
  for_random_splines([](const InterpolatingSpline& spline) {
    const int segments = spline.segment_count();
    for (int knot = 1; knot < segments; ++knot) {
      for (int order = 1; order <= 2; ++order) {
        const Eigen::Vector2d left = equation_four(spline, knot - 1, 1.0, order);
        const Eigen::Vector2d right = equation_four(spline, knot, 0.0, order);
        EXPECT_LT((left - right).norm(), 1e-11) << "knot " << knot << ", order " << order;
        EXPECT_LT((spline.derivative(knot, order) - right).norm(), 1e-11);
        const double scale = 1.0 + spline.derivative(knot, 3).norm() + spline.derivative(knot - 0.5, 3).norm();
        EXPECT_LT((spline.derivative(knot - 1e-9, order) - right).norm(), 1e-7 * scale);
      }
    }
    if (spline.closed()) {  // the seam: the end of the last segment against the start of the first
      for (int order = 1; order <= 2; ++order) {
        EXPECT_LT((spline.derivative(segments, order) - spline.derivative(0.0, order)).norm(), 1e-11) << order;
      }
    }
  });
}

TEST(InterpolatingSpline, OnePointIsConstantAndTwoOpenPointsAreAStraightSegment) {
  const Eigen::Vector2d p(0.25, -3.0), r(2.25, 1.0);
  const InterpolatingSpline single((Points2(1, 2) << p.transpose()).finished());
  EXPECT_EQ(single.segment_count(), 0);
  EXPECT_EQ(single.evaluate(0.0), p);
  EXPECT_EQ(single.derivative(0.0), Eigen::Vector2d::Zero());
  EXPECT_EQ(single.length(), 0.0);
  EXPECT_EQ(single.sample(3, PathSpacing::ArcLength), Points2(p.transpose().replicate(3, 1)));
  const InterpolatingSpline single_loop((Points2(1, 2) << p.transpose()).finished(), true);
  EXPECT_EQ(single_loop.segment_count(), 1);
  EXPECT_LT((single_loop.evaluate(0.3) - p).norm(), 1e-15);

  const InterpolatingSpline segment((Points2(2, 2) << p.transpose(), r.transpose()).finished());
  for (double s : {0.0, 0.1, 0.5, 0.77, 1.0}) {
    EXPECT_LT((segment.evaluate(s) - (p + s * (r - p))).norm(), 1e-14) << s;
    EXPECT_LT((segment.derivative(s) - (r - p)).norm(), 1e-14) << s;
    EXPECT_LT(segment.derivative(s, 2).norm(), 1e-14) << s;
  }
  EXPECT_NEAR(segment.length(), (r - p).norm(), 1e-12);
}

TEST(InterpolatingSpline, ReproducesAStraightLineWithLinearParameterisation) {
  const Eigen::Vector2d start(-1.0, 0.5), step(0.3, 0.4);
  Points2 points(7, 2);
  for (int i = 0; i < 7; ++i) points.row(i) = (start + i * step).transpose();
  const InterpolatingSpline line(points);
  for (double s = 0.0; s <= 6.0; s += 0.125) {
    EXPECT_LT((line.evaluate(s) - (start + s * step)).norm(), 1e-12) << s;
    EXPECT_LT((line.derivative(s) - step).norm(), 1e-12) << s;
  }
  EXPECT_NEAR(line.length(), 6.0 * step.norm(), 1e-12);
  const Points2 by_length = line.sample(25, PathSpacing::ArcLength);
  for (int k = 0; k < 25; ++k) {
    EXPECT_LT((row(by_length, k) - (start + 0.25 * k * step)).norm(), 1e-11) << k;
  }
  EXPECT_LT((line.sample(25, PathSpacing::Parameter) - by_length).cwiseAbs().maxCoeff(), 1e-11);
}

// Curvature of the path at s.
double curvature(const InterpolatingSpline& spline, double s) {
  const Eigen::Vector2d first = spline.derivative(s, 1), second = spline.derivative(s, 2);
  return std::abs(first.x() * second.y() - first.y() * second.x()) / std::pow(first.norm(), 3);
}

TEST(InterpolatingSpline, ArcLengthSamplesAreEquallySpacedAroundALoop) {
  const InterpolatingSpline loop(loop_points(12), true);
  const int count = 1000;
  const std::vector<double> parameters = loop.sample_parameters(count, PathSpacing::ArcLength);
  const Points2 samples = loop.sample(count, PathSpacing::ArcLength);
  const double arc = loop.length() / count;
  for (int k = 0; k < count; ++k) {
    // A chord falls short of its arc by arc^3 curvature^2 / 24 (curvature at the middle, up to
    // O(arc^5)). The curvature of the spline varies around the uneven loop (0.3 .. 0.8), enough to
    // move the chords by 4e-6 of the arc.
    const double middle = 0.5 * (parameters[k] + (k + 1 < count ? parameters[k + 1] : loop.segment_count()));
    const double expected = arc - std::pow(arc, 3) * std::pow(curvature(loop, middle), 2) / 24.0;
    const double chord = (row(samples, (k + 1) % count) - row(samples, k)).norm();
    EXPECT_NEAR(chord, expected, 1e-7 * arc) << k;
  }
  // Parameter steps on the uneven loop are visibly uneven, so the test above tells the spacings apart.
  const Points2 by_parameter = loop.sample(count, PathSpacing::Parameter);
  double shortest = INFINITY, longest = 0.0;
  for (int k = 0; k < count; ++k) {
    const double chord = (row(by_parameter, (k + 1) % count) - row(by_parameter, k)).norm();
    shortest = std::min(shortest, chord), longest = std::max(longest, chord);
  }
  EXPECT_GT(longest / shortest, 1.2);
}

TEST(InterpolatingSpline, LengthAndArcLengthParametersAreAccurate) {
  for (bool closed : {false, true}) {
    const InterpolatingSpline path(wavy_points(7, 5), closed);
    const double reference = simpson_arc_length(path, path.segment_count());
    EXPECT_NEAR(path.length(), reference, 1e-10 * reference);
    const int count = 23;
    const std::vector<double> parameters = path.sample_parameters(count, PathSpacing::ArcLength);
    const int steps = closed ? count : count - 1;
    for (int k = 0; k < count; ++k) {
      EXPECT_NEAR(simpson_arc_length(path, parameters[k]), reference * k / steps, 1e-9 * reference) << k;
    }
  }
}

TEST(InterpolatingSpline, ArcLengthSamplingCopesWithDegeneratePaths) {
  const Points2 same = Eigen::RowVector2d(0.5, 0.5).replicate(4, 1);
  const InterpolatingSpline still(same);
  EXPECT_EQ(still.length(), 0.0);
  EXPECT_EQ(still.sample_parameters(5, PathSpacing::ArcLength), still.sample_parameters(5, PathSpacing::Parameter));
  // A repeated point: the spline turns back on itself there, through a point of zero speed.
  const Points2 repeated = (Points2(4, 2) << 0, 0, 1, 0, 1, 0, 2, 1).finished();
  const InterpolatingSpline turning(repeated);
  const std::vector<double> parameters = turning.sample_parameters(40, PathSpacing::ArcLength);
  for (int k = 1; k < 40; ++k) {
    EXPECT_GT(parameters[k], parameters[k - 1]) << k;
    EXPECT_NEAR(simpson_arc_length(turning, parameters[k]), turning.length() * k / 39, 1e-7 * turning.length()) << k;
  }
}

TEST(InterpolatingSpline, SamplesRunFromStartToEnd) {
  const Points2 points = random_points(5, 7);
  const InterpolatingSpline open(points);
  const Points2 samples = open.sample(9);
  EXPECT_EQ(samples.rows(), 9);
  EXPECT_EQ(row(samples, 0), row(points, 0));
  EXPECT_EQ(row(samples, 8), row(points, 4));
  EXPECT_EQ(row(samples, 2), row(points, 1));  // s = 2 * 4 / 8
  EXPECT_EQ(open.sample(1), Points2(points.topRows(1)));
  EXPECT_EQ(open.sample_parameters(9, PathSpacing::Parameter).back(), 4.0);

  const InterpolatingSpline closed(points, true);
  const std::vector<double> parameters = closed.sample_parameters(10, PathSpacing::Parameter);
  ASSERT_EQ(parameters.size(), 10u);
  EXPECT_EQ(parameters.front(), 0.0);
  EXPECT_EQ(parameters.back(), 4.5);  // one step of 5 / 10 short of the start again
  EXPECT_EQ(closed.sample(10), closed.sample_per_segment(2));
  const std::vector<double> by_length = closed.sample_parameters(10, PathSpacing::ArcLength);
  EXPECT_EQ(by_length.front(), 0.0);
  EXPECT_LT(by_length.back(), 5.0);
}

TEST(InterpolatingSpline, EveryUserPointIsASamplePerSegment) {
  for_random_splines([](const InterpolatingSpline& spline) {
    for (int frames : {1, 3, 8}) {
      const Points2 samples = spline.sample_per_segment(frames);
      ASSERT_EQ(samples.rows(), spline.segment_count() * frames + (spline.closed() ? 0 : 1));
      for (int i = 0; i < spline.point_count(); ++i) {
        EXPECT_EQ(row(samples, i * frames), row(spline.points(), i)) << "point " << i;
      }
      for (int r = 0; r < samples.rows(); ++r) {
        const double s = r / frames + static_cast<double>(r % frames) / frames;
        EXPECT_LT((row(samples, r) - spline.evaluate(s)).norm(), 1e-15);
      }
    }
  });
}

// An edited spline must equal a fresh spline through the edited points.
void expect_same_curve(const InterpolatingSpline& edited, const Points2& points) {
  const InterpolatingSpline fresh(points, edited.closed());
  ASSERT_EQ(edited.points(), points);
  ASSERT_EQ(edited.control_points().rows(), fresh.control_points().rows());
  EXPECT_LT((edited.control_points() - fresh.control_points()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_DOUBLE_EQ(edited.length(), fresh.length());
  for (int i = 0; i < edited.point_count(); ++i) EXPECT_EQ(edited.evaluate(i), row(points, i));
}

TEST(InterpolatingSpline, EditsReSolveTheCurve) {
  for (bool closed : {false, true}) {
    SCOPED_TRACE(closed ? "closed" : "open");
    const Points2 points = random_points(6, 11);
    InterpolatingSpline spline(Points2(0, 2), closed);
    for (int i = 0; i < 6; ++i) {
      spline.append(row(points, i));
      expect_same_curve(spline, points.topRows(i + 1));
    }
    spline.move_point(2, Eigen::Vector2d(3.0, -2.0));
    Points2 moved = points;
    moved.row(2) << 3.0, -2.0;
    expect_same_curve(spline, moved);
    spline.remove_last();
    expect_same_curve(spline, moved.topRows(5));
    while (spline.point_count() > 0) spline.remove_last();
    EXPECT_EQ(spline.control_points().rows(), 0);
    EXPECT_EQ(spline.length(), 0.0);
  }
}

TEST(InterpolatingSpline, InsertOnCurveAddsTheCurvePointBetweenItsNeighbours) {
  for (bool closed : {false, true}) {
    SCOPED_TRACE(closed ? "closed" : "open");
    const Points2 points = random_points(5, 3);
    const InterpolatingSpline original(points, closed);
    for (double s : {0.4, 2.5, original.segment_count() - 0.25}) {
      InterpolatingSpline spline = original;
      const Eigen::Vector2d on_curve = spline.evaluate(s);
      const int index = spline.insert_on_curve(s);
      EXPECT_EQ(index, static_cast<int>(std::floor(s)) + 1);
      Points2 expected(6, 2);
      expected << points.topRows(index), on_curve.transpose(), points.bottomRows(5 - index);
      expect_same_curve(spline, expected);
    }
    InterpolatingSpline unchanged = original;
    EXPECT_EQ(unchanged.insert_on_curve(3.0), 3);  // a user point is already there
    EXPECT_EQ(unchanged.insert_on_curve(unchanged.segment_count()), closed ? 0 : 4);
    EXPECT_EQ(unchanged.points(), points);
  }
}

TEST(InterpolatingSpline, InsertOnCurveChangesTheCurveOnlyLocally) {
  const InterpolatingSpline original(wavy_points(12, 3));
  InterpolatingSpline inserted = original;
  inserted.insert_on_curve(1.5);
  // Old segment j is new segment j + 1 beyond the new point; their distance decays by about
  // 2 - sqrt(3) = 0.27 per segment, the decay of eq. (4)'s tridiagonal inverse.
  std::vector<double> change;
  for (int segment = 2; segment <= 8; ++segment) {
    double largest = 0.0;
    for (double t = 0.0; t <= 1.0; t += 0.02) {
      largest = std::max(largest, (original.evaluate(segment + t) - inserted.evaluate(segment + 1 + t)).norm());
    }
    change.push_back(largest);
  }
  for (std::size_t k = 1; k < change.size(); ++k) EXPECT_LT(change[k], 0.3 * change[k - 1]) << k;
}

TEST(InterpolatingSpline, NearestParameterFindsPointsOnTheCurve) {
  const InterpolatingSpline wave(wavy_points(8, 2));
  const InterpolatingSpline loop(loop_points(9), true);
  for (const InterpolatingSpline* spline : {&wave, &loop}) {
    for (double s = 0.05; s < spline->segment_count(); s += 0.3) {
      EXPECT_NEAR(spline->nearest_parameter(spline->evaluate(s)), s, 1e-9);
    }
    EXPECT_EQ(spline->nearest_parameter(spline->evaluate(2.0)), 2.0);
  }
}

TEST(InterpolatingSpline, NearestParameterIsTheGlobalMinimum) {
  for_random_splines([](const InterpolatingSpline& spline) {
    const Points2 dense = spline.sample(2001);
    for (const Eigen::Vector2d query : {Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(1.5, 1.1), Eigen::Vector2d(0, 0)}) {
      const double s = spline.nearest_parameter(query);
      const double distance = (spline.evaluate(s) - query).norm();
      const double dense_distance = (dense.rowwise() - query.transpose()).rowwise().norm().minCoeff();
      EXPECT_LE(distance, dense_distance + 1e-12);
    }
  });
}

TEST(InterpolatingSpline, SolvesLongPaths) {
  const Points2 points = random_points(20000, 9);
  for (bool closed : {false, true}) {
    const InterpolatingSpline spline(points, closed);
    const Points2& q = spline.control_points();
    double worst = 0.0;
    for (int i = 0; i < spline.point_count(); ++i) {
      worst = std::max(worst, ((row(q, i) + 4.0 * row(q, i + 1) + row(q, i + 2)) / 6.0 - row(points, i)).norm());
    }
    EXPECT_LT(worst, 1e-12);
  }
}

TEST(InterpolatingSpline, SetClosedReSolves) {
  const Points2 points = random_points(4, 21);
  InterpolatingSpline spline(points);
  spline.set_closed(true);
  EXPECT_EQ(spline.segment_count(), 4);
  expect_same_curve(spline, points);
  spline.set_closed(false);
  EXPECT_EQ(spline.segment_count(), 3);
  expect_same_curve(spline, points);
}

TEST(InterpolatingSpline, RejectsBadInput) {
  const double nan = std::nan("");
  Points2 with_nan = random_points(3, 1);
  with_nan(1, 0) = nan;
  EXPECT_EQ(invalid_argument_message([&] { InterpolatingSpline{with_nan}; }),
            "points row 1 holds a NaN or infinite coordinate");

  InterpolatingSpline empty;
  EXPECT_EQ(empty.point_count(), 0);
  EXPECT_EQ(empty.segment_count(), 0);
  EXPECT_EQ(empty.length(), 0.0);
  EXPECT_EQ(invalid_argument_message([&] { empty.evaluate(0.0); }), "the path has no points");
  EXPECT_EQ(invalid_argument_message([&] { empty.derivative(0.0); }), "the path has no points");
  EXPECT_EQ(invalid_argument_message([&] { empty.sample(3); }), "the path has no points");
  EXPECT_EQ(invalid_argument_message([&] { empty.sample_per_segment(3); }), "the path has no points");
  EXPECT_EQ(invalid_argument_message([&] { empty.nearest_parameter(Eigen::Vector2d::Zero()); }),
            "the path has no points");
  EXPECT_EQ(invalid_argument_message([&] { empty.insert_on_curve(0.0); }), "the path has no points");
  EXPECT_EQ(invalid_argument_message([&] { empty.remove_last(); }), "the path has no points");
  EXPECT_THROW(empty.append(Eigen::Vector2d(nan, 0.0)), std::invalid_argument);
  EXPECT_EQ(empty.point_count(), 0);

  InterpolatingSpline spline(random_points(4, 2));
  EXPECT_EQ(invalid_argument_message([&] { spline.move_point(4, Eigen::Vector2d::Zero()); }),
            "point index 4 is outside [0, 4)");
  EXPECT_THROW(spline.move_point(-1, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_EQ(invalid_argument_message([&] { spline.move_point(0, Eigen::Vector2d(nan, 1.0)); }),
            "point (nan, 1) is not finite");
  EXPECT_THROW(spline.append(Eigen::Vector2d(0.0, INFINITY)), std::invalid_argument);
  EXPECT_EQ(invalid_argument_message([&] { spline.evaluate(3.5); }), "parameter 3.5 is outside [0, 3]");
  EXPECT_THROW(spline.evaluate(-1e-12), std::invalid_argument);
  EXPECT_THROW(spline.evaluate(nan), std::invalid_argument);
  EXPECT_THROW(spline.insert_on_curve(nan), std::invalid_argument);
  EXPECT_THROW(spline.nearest_parameter(Eigen::Vector2d(nan, 0.0)), std::invalid_argument);
  EXPECT_EQ(invalid_argument_message([&] { spline.derivative(1.0, 0); }), "derivative order 0 is outside 1 .. 3");
  EXPECT_THROW(spline.derivative(1.0, 4), std::invalid_argument);
  EXPECT_EQ(invalid_argument_message([&] { spline.sample(0); }), "sample count 0 must be at least 1");
  EXPECT_THROW(spline.sample_parameters(-2, PathSpacing::ArcLength), std::invalid_argument);
  EXPECT_EQ(invalid_argument_message([&] { spline.sample_per_segment(0); }), "frames_per_segment 0 must be at least 1");
  expect_same_curve(spline, random_points(4, 2));  // failed edits left the spline as it was
}

}  // namespace
}  // namespace shape_manifold::test
