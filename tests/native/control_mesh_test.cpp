#include "shape_manifold/control_mesh.h"

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_io.h"
#include "shape_manifold/mesh_topology.h"
#include "shape_manifold/shape_layout.h"

#include <Eigen/LU>
#include "expect_invalid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace shape_manifold {
namespace {

using test::expect_invalid;

Points2 random_points(int count, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  Points2 points(count, 2);
  for (Eigen::Index i = 0; i < points.size(); ++i) points.data()[i] = coordinate(random);
  return points;
}

/// Twice the signed area of (a, b, c): positive when counter-clockwise.
double orientation(const Eigen::RowVector2d& a, const Eigen::RowVector2d& b, const Eigen::RowVector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

/// Positive when d lies inside the circumcircle of the counter-clockwise triangle (a, b, c).
double incircle(const Eigen::RowVector2d& a, const Eigen::RowVector2d& b, const Eigen::RowVector2d& c,
                const Eigen::RowVector2d& d) {
  Eigen::Matrix3d m;
  for (int row = 0; row < 3; ++row) {
    const Eigen::RowVector2d p = (row == 0 ? a : row == 1 ? b : c) - d;
    m.row(row) << p.x(), p.y(), p.squaredNorm();
  }
  return m.determinant();
}

/// Number of points on the convex hull (Andrew's monotone chain; points in general position).
int hull_size(const Points2& points) {
  std::vector<int> order(points.rows());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return std::make_pair(points(a, 0), points(a, 1)) < std::make_pair(points(b, 0), points(b, 1));
  });
  std::vector<int> hull;
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t start = hull.size();
    for (int i : order) {
      while (hull.size() >= start + 2 &&
             orientation(points.row(hull[hull.size() - 2]), points.row(hull.back()), points.row(i)) <= 0.0) {
        hull.pop_back();
      }
      hull.push_back(i);
    }
    hull.pop_back();  // the chain's last point starts the other chain
    std::reverse(order.begin(), order.end());
  }
  return static_cast<int>(hull.size());
}

/// Expects a valid triangulation of the convex hull of `points` in general position, triangles
/// counter-clockwise and in canonical order.
void expect_delaunay(const Points2& points, const Triangles& triangles) {
  const int n = static_cast<int>(points.rows());
  EXPECT_EQ(triangles.rows(), 2 * n - 2 - hull_size(points));
  std::set<std::pair<int, int>> directed_edges;
  std::set<int> used;
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    const int a = triangles(t, 0), b = triangles(t, 1), c = triangles(t, 2);
    EXPECT_TRUE(a < b && a < c) << "triangle " << t << " starts at its lowest index";
    if (t > 0) EXPECT_TRUE(std::lexicographical_compare(&triangles(t - 1, 0), &triangles(t - 1, 0) + 3,
                                                        &triangles(t, 0), &triangles(t, 0) + 3));
    EXPECT_GT(orientation(points.row(a), points.row(b), points.row(c)), 0.0) << "triangle " << t << " is CCW";
    for (int corner = 0; corner < 3; ++corner) {
      EXPECT_TRUE(directed_edges.emplace(triangles(t, corner), triangles(t, (corner + 1) % 3)).second)
          << "a directed edge of triangle " << t << " appears twice: overlapping or inconsistent triangles";
      used.insert(triangles(t, corner));
    }
    for (int d = 0; d < n; ++d) {
      if (d == a || d == b || d == c) continue;
      EXPECT_LE(incircle(points.row(a), points.row(b), points.row(c), points.row(d)), 1e-12)
          << "point " << d << " lies inside the circumcircle of triangle " << t;
    }
  }
  EXPECT_EQ(static_cast<int>(used.size()), n) << "every point is a vertex";
}

TEST(DelaunayTest, RandomPointSetsGiveEmptyCircumcirclesCounterClockwise) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Points2 points = random_points(3 + static_cast<int>(seed) * 3, seed);
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_delaunay(points, delaunay_triangulation(points));
  }
}

TEST(DelaunayTest, RenumberingThePointsRenumbersTheTriangles) {
  const Points2 points = random_points(25, 30);
  std::vector<int> permutation(points.rows());
  std::iota(permutation.begin(), permutation.end(), 0);
  std::shuffle(permutation.begin(), permutation.end(), std::mt19937(31));
  Points2 permuted(points.rows(), 2);
  for (Eigen::Index i = 0; i < points.rows(); ++i) permuted.row(i) = points.row(permutation[i]);
  const auto triangle_set = [](const Triangles& triangles, const std::vector<int>& label) {
    std::set<std::array<int, 3>> result;
    for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
      std::array<int, 3> triangle{label[triangles(t, 0)], label[triangles(t, 1)], label[triangles(t, 2)]};
      std::rotate(triangle.begin(), std::min_element(triangle.begin(), triangle.end()), triangle.end());
      result.insert(triangle);
    }
    return result;
  };
  std::vector<int> identity(points.rows());
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_EQ(triangle_set(delaunay_triangulation(permuted), permutation),
            triangle_set(delaunay_triangulation(points), identity));
}

TEST(DelaunayTest, ThreePointsInClockwiseOrderGiveOneCounterClockwiseTriangle) {
  Points2 points(3, 2);
  points << 0, 0, 0, 1, 1, 0;
  const Triangles triangles = delaunay_triangulation(points);
  ASSERT_EQ(triangles.rows(), 1);
  EXPECT_EQ(triangles.row(0), Eigen::RowVector3i(0, 2, 1));
}

TEST(DelaunayTest, CocircularPointsGiveAValidTriangulation) {
  Points2 square(5, 2);
  square << 0, 0, 1, 0, 1, 1, 0, 1, 2, 0.5;
  const Triangles triangles = delaunay_triangulation(square);
  EXPECT_EQ(triangles.rows(), 3);
  EXPECT_TRUE(delaunay_triangulation(square) == triangles) << "the same choice for the same input";
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    const auto corner = [&](int c) { return square.row(triangles(t, c)); };
    EXPECT_GT(orientation(corner(0), corner(1), corner(2)), 0.0) << "triangle " << t << " is CCW";
  }
}

TEST(DelaunayTest, FewerThanThreePointsAreRefused) {
  for (int n : {0, 1, 2}) {
    expect_invalid([&] { delaunay_triangulation(random_points(n, 40)); },
                   {"at least 3 points", "got " + std::to_string(n)});
  }
}

TEST(DelaunayTest, NonFinitePointsAreRefused) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity()}) {
    Points2 points = random_points(6, 41);
    points(3, 1) = bad;
    expect_invalid([&] { delaunay_triangulation(points); }, {"points row 3", "NaN or infinite"});
  }
}

TEST(DelaunayTest, ACleanTriangleOutOfScaleIsRefusedAsSuchNotAsCollinear) {
  Points2 triangle(3, 2);
  triangle << 0, 0, 1, 0, 0, 1;
  expect_invalid([&] { delaunay_triangulation(1e-300 * triangle); }, {"a scale too small to compute with"});
  expect_invalid([&] { delaunay_triangulation(1e300 * triangle); }, {"points row 1", "too large to compute with"});
  EXPECT_EQ(delaunay_triangulation(1e-90 * triangle).rows(), 1);
  EXPECT_EQ(delaunay_triangulation(1e29 * triangle).rows(), 1);
}

TEST(DelaunayTest, CoincidentPointsAreRefusedByIndex) {
  Points2 points = random_points(6, 42);
  points.row(4) = points.row(1);
  expect_invalid([&] { delaunay_triangulation(points); }, {"points 1 and 4 coincide"});
}

TEST(DelaunayTest, CollinearPointsAreRefused) {
  Points2 exactly(4, 2), up_to_rounding(5, 2);
  exactly << 0, 0, 2, 1, 4, 2, -2, -1;
  for (int i = 0; i < 5; ++i) up_to_rounding.row(i) << 0.3 * i - 1.0, 0.6 * i + 2.0;
  expect_invalid([&] { delaunay_triangulation(exactly); }, {"collinear", "4 points"});
  expect_invalid([&] { delaunay_triangulation(up_to_rounding); }, {"collinear", "5 points"});
}

TEST(ControlMeshTest, LayoutOfTheLionPosesTriangulates) {
  const std::filesystem::path folder = std::filesystem::path(SHAPE_MANIFOLD_DATASETS) / "lion-poses";
  if (!std::filesystem::is_directory(folder)) {
    GTEST_SKIP() << "shared data set " << folder << " not found (it is not part of the repository)";
  }
  std::vector<PolygonMesh> meshes;
  for (int pose = 1; pose <= 9; ++pose) {
    meshes.push_back(read_mesh((folder / ("lion-0" + std::to_string(pose) + ".obj")).string()));
  }
  const PolygonMesh& first = meshes.front();
  const MeshTopology topology =
      MeshTopology::from_polygons(static_cast<int>(first.positions.rows()), first.corner_vertices, first.polygon_sizes);
  RowMatrix poses(static_cast<Eigen::Index>(meshes.size()), first.positions.size());
  for (Eigen::Index pose = 0; pose < poses.rows(); ++pose) {
    poses.row(pose) = meshes[static_cast<std::size_t>(pose)].positions.reshaped<Eigen::RowMajor>().transpose();
  }
  const RowMatrix features = pose_features(topology, poses);
  for (LayoutMethod method : {LayoutMethod::LLE, LayoutMethod::Isomap, LayoutMethod::LTSA}) {
    LayoutOptions options;
    options.method = method;
    const Points2 layout = compute_layout(features, options);
    ASSERT_EQ(layout.rows(), 9);
    ASSERT_TRUE(layout.allFinite());
    const Triangles triangles = delaunay_triangulation(layout);
    EXPECT_GE(triangles.rows(), 7) << "9 points, at most 9 on the hull";
    for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
      const auto corner = [&](int c) { return layout.row(triangles(t, c)); };
      EXPECT_GT(orientation(corner(0), corner(1), corner(2)), 0.0) << "triangle " << t << " is CCW";
    }
  }
}

}  // namespace
}  // namespace shape_manifold
