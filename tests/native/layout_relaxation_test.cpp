// relax_layout: valid, better-shaped triangles over families of layouts, the equilateral minimum,
// similarity equivariance, independence of the input's interior positions, and bad input.
#include "shape_manifold/layout_relaxation.h"

#include "shape_manifold/control_mesh.h"

#include "expect_invalid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace shape_manifold {
namespace {

using test::expect_invalid;

/// A family of layouts as LLE produces them: spread, bunched into clusters, squeezed towards a line.
struct LayoutFamily {
  std::string name;
  std::function<Points2(int n, std::mt19937& random)> make;
};

std::vector<LayoutFamily> layout_families() {
  return {
      {"spread", [](int n, std::mt19937& random) {
         std::normal_distribution<double> normal;
         Points2 points(n, 2);
         for (Eigen::Index i = 0; i < points.size(); ++i) points.data()[i] = normal(random);
         return points;
       }},
      {"clustered", [](int n, std::mt19937& random) {
         std::normal_distribution<double> normal;
         const Eigen::Matrix<double, 3, 2> centres = Eigen::Matrix<double, 3, 2>::Random();
         Points2 points(n, 2);
         for (int i = 0; i < n; ++i) points.row(i) = centres.row(i % 3) + 0.01 * Eigen::RowVector2d(normal(random), normal(random));
         return points;
       }},
      {"squeezed", [](int n, std::mt19937& random) {
         std::normal_distribution<double> normal;
         Points2 points(n, 2);
         for (int i = 0; i < n; ++i) points.row(i) << normal(random), 0.1 * normal(random);
         return points;
       }},
  };
}

/// Twice the signed area of triangle t.
double doubled_area(const Points2& points, const Triangles& triangles, Eigen::Index t) {
  const Eigen::RowVector2d a = points.row(triangles(t, 0)), b = points.row(triangles(t, 1)), c = points.row(triangles(t, 2));
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

/// Smallest interior angle of any triangle, in degrees.
double smallest_angle(const Points2& points, const Triangles& triangles) {
  double smallest = 180.0;
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector2d p = points.row(triangles(t, k));
      const Eigen::RowVector2d u = points.row(triangles(t, (k + 1) % 3)) - p, v = points.row(triangles(t, (k + 2) % 3)) - p;
      smallest = std::min(smallest, std::acos(std::clamp(u.dot(v) / (u.norm() * v.norm()), -1.0, 1.0)) * 180.0 / M_PI);
    }
  }
  return smallest;
}

/// Largest distance between the points of `a` and of the least-squares similarity image of `b` on `a`.
double distance_up_to_similarity(const Points2& a, const Points2& b) {
  const Eigen::RowVector2d ca = a.colwise().mean(), cb = b.colwise().mean();
  std::complex<double> numerator = 0.0;
  double denominator = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const std::complex<double> p(b(i, 0) - cb.x(), b(i, 1) - cb.y()), q(a(i, 0) - ca.x(), a(i, 1) - ca.y());
    numerator += std::conj(p) * q;
    denominator += std::norm(p);
  }
  const std::complex<double> z = numerator / denominator;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const std::complex<double> p = z * std::complex<double>(b(i, 0) - cb.x(), b(i, 1) - cb.y());
    worst = std::max(worst, std::hypot(p.real() + ca.x() - a(i, 0), p.imag() + ca.y() - a(i, 1)));
  }
  return worst;
}

double diagonal(const Points2& points) { return (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm(); }

TEST(LayoutRelaxation, KeepsEveryTriangleValidAndRemovesSlivers) {
  for (const LayoutFamily& family : layout_families()) {
    std::mt19937 random(5);
    for (int trial = 0; trial < 20; ++trial) {
      const int n = 4 + trial;
      const Points2 layout = family.make(n, random);
      const Triangles triangles = delaunay_triangulation(layout);
      const Points2 relaxed = relax_layout(layout, triangles);
      ASSERT_EQ(relaxed.rows(), n);
      ASSERT_TRUE(relaxed.allFinite());
      for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
        EXPECT_GT(doubled_area(relaxed, triangles, t), 0.0) << family.name << " n " << n << " triangle " << t;
      }
      // No connectivity of a Delaunay triangulation of up to 23 points forces angles this small.
      EXPECT_GE(smallest_angle(relaxed, triangles), 5.0) << family.name << " n " << n;
      EXPECT_GE(smallest_angle(relaxed, triangles), std::min(smallest_angle(layout, triangles), 5.0));
    }
  }
}

TEST(LayoutRelaxation, AnEquilateralPatchIsAlreadyRelaxed) {
  // A hexagon of six unit equilateral triangles around a centre: the energy's minimum.
  Points2 hexagon(7, 2);
  hexagon.row(0) << 0.0, 0.0;
  for (int k = 0; k < 6; ++k) hexagon.row(k + 1) << std::cos(k * M_PI / 3.0), std::sin(k * M_PI / 3.0);
  Triangles fan(6, 3);
  for (int k = 0; k < 6; ++k) fan.row(k) << 0, k + 1, (k + 1) % 6 + 1;
  EXPECT_LE((relax_layout(hexagon, fan) - hexagon).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(LayoutRelaxation, FollowsASimilarityOfItsInput) {
  std::mt19937 random(9);
  const Points2 layout = layout_families()[0].make(12, random);
  const Triangles triangles = delaunay_triangulation(layout);
  const double angle = 0.7, scale = 3.5;
  Eigen::Matrix2d rotation;
  rotation << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  const Eigen::RowVector2d shift(4.0, -2.0);
  const auto moved = [&](const Points2& points) {
    return Points2((scale * points * rotation.transpose()).rowwise() + shift);
  };
  const Points2 relaxed = relax_layout(layout, triangles);
  EXPECT_LE((relax_layout(moved(layout), triangles) - moved(relaxed)).cwiseAbs().maxCoeff(), 1e-9 * scale * diagonal(layout));
}

TEST(LayoutRelaxation, DependsOnTheConnectivityNotOnWhereThePointsWere) {
  std::mt19937 random(21);
  const Points2 layout = layout_families()[0].make(15, random);
  const Triangles triangles = delaunay_triangulation(layout);
  Points2 jiggled = layout;
  jiggled += 0.05 * Points2::Random(layout.rows(), 2);  // same triangles, other positions
  const Points2 a = relax_layout(layout, triangles), b = relax_layout(jiggled, triangles);
  EXPECT_LE(distance_up_to_similarity(a, b), 1e-9 * diagonal(a));
}

TEST(LayoutRelaxation, ClockwiseTrianglesGiveTheMirrorImageKeepingTheirWindingAndSize) {
  std::mt19937 random(13);
  const Points2 layout = layout_families()[0].make(12, random);
  const Triangles triangles = delaunay_triangulation(layout);
  const auto mirrored = [](Points2 points) {
    points.col(0) *= -1.0;
    return points;
  };
  const Points2 relaxed = relax_layout(layout, triangles);
  const Points2 relaxed_mirror = relax_layout(mirrored(layout), triangles);  // the triangles are clockwise there
  EXPECT_LE((relaxed_mirror - mirrored(relaxed)).cwiseAbs().maxCoeff(), 1e-9 * diagonal(layout));
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) EXPECT_LT(doubled_area(relaxed_mirror, triangles, t), 0.0) << t;
}

TEST(LayoutRelaxation, RejectsWhatIsNotATriangulatedDisk) {
  Points2 points(6, 2);
  points << 0, 0, 1, 0, 0, 1, 3, 0, 4, 0, 3, 1;
  Triangles two_pieces(2, 3);
  two_pieces << 0, 1, 2, 3, 4, 5;
  expect_invalid([&] { relax_layout(points, two_pieces); }, {"disk"});
  Triangles out_of_range(1, 3);
  out_of_range << 0, 1, 9;
  expect_invalid([&] { relax_layout(points.topRows(3), out_of_range); }, {"point 9", "outside"});
  Triangles unused(1, 3);
  unused << 0, 1, 2;
  expect_invalid([&] { relax_layout(points.topRows(4), unused); }, {"point 3", "no triangle"});
  Triangles flipped(2, 3);
  flipped << 0, 1, 2, 0, 1, 3;  // edge 0-1 twice in one direction
  expect_invalid([&] { relax_layout(points.topRows(4), flipped); }, {"edge 0-1", "direction"});
  Points2 not_finite = points.topRows(3);
  not_finite(1, 1) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { relax_layout(not_finite, unused); }, {"NaN"});
  expect_invalid([&] { relax_layout(Points2::Zero(3, 2), unused); }, {"coincide"});
}

}  // namespace
}  // namespace shape_manifold
