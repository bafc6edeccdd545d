// ShapeDomain: the inverse of the domain map (round trips, keyframes), partition of unity, continuity
// and C2 smoothness of weights_at in a regular region, snapping of outside points to the outline, the
// outline and tessellation, determinism and input checks.

#include "shape_manifold/shape_domain.h"

#include "expect_invalid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace shape_manifold::test {

// Defined in loop_surface_test.cpp (same executable): name, keyframe points, triangles of each mesh.
std::vector<std::tuple<std::string, Points2, Triangles>> shared_control_meshes();

namespace {

struct Mesh {
  std::string name;
  Points2 points;
  Triangles triangles;
  int vertex_count() const { return static_cast<int>(points.rows()); }
};

std::vector<Mesh> control_meshes() {
  std::vector<Mesh> meshes;
  for (const auto& [name, points, triangles] : shared_control_meshes()) meshes.push_back({name, points, triangles});
  return meshes;
}

Mesh mesh_named(const std::string& name) {
  for (const Mesh& mesh : control_meshes()) {
    if (mesh.name == name) return mesh;
  }
  throw std::logic_error("no control mesh " + name);
}

ShapeDomain make_domain(const Mesh& mesh, InterpolationMode mode = InterpolationMode::Exact, int rate = 16) {
  return ShapeDomain(LoopSurface(mesh.vertex_count(), mesh.triangles, {mode, 5}), mesh.points, rate);
}

Eigen::VectorXd weights_of(const LoopSurface& surface, int face, double u, double v) {
  Eigen::VectorXd weights;
  surface.evaluate(face, u, v, weights);
  return weights;
}

/// Random face and uniform random (u, v) in its parameter triangle.
std::tuple<int, double, double> random_location(const LoopSurface& surface, std::mt19937& random) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double u = unit(random), v = unit(random);
  if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
  return {static_cast<int>(random() % surface.face_count()), u, v};
}

double distance_to_polyline(const Points2& closed, const Eigen::Vector2d& x) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index s = 0; s < closed.rows(); ++s) {
    const Eigen::Vector2d a = closed.row(s), b = closed.row((s + 1) % closed.rows());
    const double along = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + along * (b - a) - x).norm());
  }
  return best;
}

double nearest_vertex_distance(const Points2& points, const Eigen::Vector2d& x) {
  return (points.rowwise() - x.transpose()).rowwise().norm().minCoeff();
}

double signed_area(const Points2& closed) {
  double twice = 0.0;
  for (Eigen::Index s = 0; s < closed.rows(); ++s) {
    const Eigen::Index t = (s + 1) % closed.rows();
    twice += closed(s, 0) * closed(t, 1) - closed(t, 0) * closed(s, 1);
  }
  return 0.5 * twice;
}

class EveryDomain : public testing::TestWithParam<Mesh> {};

TEST_P(EveryDomain, LocateInvertsTheDomainMap) {
  for (const InterpolationMode mode : {InterpolationMode::Exact, InterpolationMode::Progressive}) {
    const ShapeDomain domain = make_domain(GetParam(), mode);
    std::mt19937 random(5);
    for (int sample = 0; sample < 300; ++sample) {
      const auto [face, u, v] = random_location(domain.surface(), random);
      const Eigen::Vector2d x = domain.point(face, u, v);
      const ShapeDomain::Location location = domain.locate(x);
      EXPECT_TRUE(location.inside) << "face " << face << " (" << u << ", " << v << ")";
      EXPECT_LT((location.point - x).norm(), 1e-9) << "face " << face << " (" << u << ", " << v << ")";
      EXPECT_LT((domain.point(location.face, location.u, location.v) - x).norm(), 1e-9);
      // An unfolded domain map is one-to-one: the same point has the same weights.
      EXPECT_LT((domain.weights_at(x) - weights_of(domain.surface(), face, u, v)).cwiseAbs().maxCoeff(), 1e-8);
    }
  }
}

TEST_P(EveryDomain, KeyframePointsGiveTheirKeyframe) {
  const Mesh& mesh = GetParam();
  const ShapeDomain domain = make_domain(mesh);
  for (int j = 0; j < mesh.vertex_count(); ++j) {
    const Eigen::VectorXd weights = domain.weights_at(mesh.points.row(j).transpose());
    EXPECT_LT((weights - Eigen::VectorXd::Unit(mesh.vertex_count(), j)).cwiseAbs().maxCoeff(), 1e-9)
        << "keyframe " << j;
  }
  // Progressive mode misses the keyframes: the projected keyframe is the limit point of vertex j.
  const ShapeDomain progressive = make_domain(mesh, InterpolationMode::Progressive);
  for (int j = 0; j < mesh.vertex_count(); ++j) {
    const auto [face, u, v] = progressive.surface().vertex_location(j);
    const Eigen::VectorXd expected = weights_of(progressive.surface(), face, u, v);
    EXPECT_LT((progressive.weights_at(progressive.point(face, u, v)) - expected).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST_P(EveryDomain, WeightsSumToOneInsideAndOutside) {
  const ShapeDomain domain = make_domain(GetParam());
  const Points2& points = domain.keyframe_points();
  const Eigen::Vector2d low = points.colwise().minCoeff(), high = points.colwise().maxCoeff();
  std::mt19937 random(9);
  std::uniform_real_distribution<double> unit(-0.25, 1.25);
  for (int sample = 0; sample < 300; ++sample) {
    const Eigen::Vector2d x = low.array() + (high - low).array() * Eigen::Array2d(unit(random), unit(random));
    const Eigen::VectorXd weights = domain.weights_at(x);
    ASSERT_EQ(weights.size(), points.rows());
    EXPECT_NEAR(weights.sum(), 1.0, 1e-10);
  }
}

TEST_P(EveryDomain, WeightsChangeContinuouslyAlongLines) {
  const ShapeDomain domain = make_domain(GetParam());
  std::mt19937 random(13);
  for (int line = 0; line < 5; ++line) {
    const auto [f0, u0, v0] = random_location(domain.surface(), random);
    const auto [f1, u1, v1] = random_location(domain.surface(), random);
    const Eigen::Vector2d a = domain.point(f0, u0, v0), b = domain.point(f1, u1, v1);
    const int steps = 2000;
    std::vector<double> change;
    Eigen::VectorXd previous = domain.weights_at(a);
    for (int i = 1; i <= steps; ++i) {
      const Eigen::VectorXd weights = domain.weights_at(a + (b - a) * (static_cast<double>(i) / steps));
      change.push_back((weights - previous).cwiseAbs().maxCoeff());
      previous = weights;
    }
    // A jump would be one step changing far more than its neighbours.
    for (std::size_t i = 1; i + 1 < change.size(); ++i) {
      EXPECT_LE(change[i], 3.0 * std::max(change[i - 1], change[i + 1]) + 1e-9) << "line " << line << " step " << i;
    }
  }
}

/// Largest |k-th difference| / h^k of the weights at `count` + 1 points from a to b.
std::array<double, 2> scaled_differences(const ShapeDomain& domain, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                         int count) {
  const double h = (b - a).norm() / count;
  std::vector<Eigen::VectorXd> weights;
  for (int i = 0; i <= count; ++i) weights.push_back(domain.weights_at(a + (b - a) * (static_cast<double>(i) / count)));
  std::array<double, 2> largest{0.0, 0.0};
  for (int i = 0; i + 3 <= count; ++i) {
    const Eigen::VectorXd second = weights[i + 2] - 2.0 * weights[i + 1] + weights[i];
    const Eigen::VectorXd third = weights[i + 3] - 3.0 * weights[i + 2] + 3.0 * weights[i + 1] - weights[i];
    largest[0] = std::max(largest[0], second.cwiseAbs().maxCoeff() / (h * h));
    largest[1] = std::max(largest[1], third.cwiseAbs().maxCoeff() / (h * h * h));
  }
  return largest;
}

// Away from extraordinary vertices the surface is made of quartic box splines, C2 across their edges,
// and so is the inverse of the domain map: second differences converge and third differences stay
// bounded as the step halves (a jump of the second derivative across a face edge would make the
// third difference grow like 1/h).
TEST(ShapeDomainSmoothness, WeightsAreC2InARegularRegion) {
  const ShapeDomain domain = make_domain(mesh_named("regular_lattice3"));
  const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> lines = {
      {{-1.1, -0.4}, {1.0, 0.5}}, {{-0.3, -1.1}, {0.4, 1.1}}, {{-1.0, 0.7}, {1.1, -0.6}}};
  for (const auto& [a, b] : lines) {
    const std::array<double, 2> coarse = scaled_differences(domain, a, b, 600);
    const std::array<double, 2> fine = scaled_differences(domain, a, b, 1200);
    EXPECT_NEAR(fine[0], coarse[0], 0.1 * coarse[0]) << "second differences converge";
    EXPECT_LT(fine[1], 1.3 * coarse[1]) << "third differences stay bounded";
    EXPECT_LT(coarse[1], 1e3) << "bounded third derivative";
  }
}

TEST_P(EveryDomain, OutsidePointsSnapToTheOutline) {
  const ShapeDomain domain = make_domain(GetParam());
  const Points2 outline = domain.outline();
  const Eigen::Vector2d centre = outline.colwise().mean();
  const double radius = (outline.rowwise() - centre.transpose()).rowwise().norm().maxCoeff();
  for (const double factor : {1.02, 1.3, 3.0}) {
    for (int i = 0; i < 48; ++i) {
      const double angle = 2.0 * M_PI * (i + 0.37) / 48.0;
      const Eigen::Vector2d x = centre + factor * radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      const ShapeDomain::Location location = domain.locate(x);
      EXPECT_FALSE(location.inside);
      const double distance = (x - location.point).norm();
      // Outline points lie on the limit boundary: its nearest point is at most as far as theirs.
      EXPECT_LE(distance, nearest_vertex_distance(outline, x) + 1e-9) << "factor " << factor << " angle " << angle;
      // The outline's chords cut the curved boundary by their sagitta, about 1e-3 of the radius here.
      EXPECT_LT(distance_to_polyline(outline, location.point), 5e-3 * radius) << "on the outline";
      const ShapeDomain::Location again = domain.locate(location.point);
      EXPECT_LT((again.point - location.point).norm(), 1e-9) << "a snapped point is a domain point";
      EXPECT_NEAR(domain.weights_at(x).sum(), 1.0, 1e-10);
    }
  }
}

TEST_P(EveryDomain, OutlineIsTheCounterClockwiseBoundary) {
  const Mesh& mesh = GetParam();
  const ShapeDomain domain = make_domain(mesh);
  const Points2 outline = domain.outline();
  EXPECT_EQ(outline.rows() % domain.tessellation_rate(), 0);
  EXPECT_GT(signed_area(outline), 0.0);
  // Corner keyframes (on one face only) are interpolated and lie on the outline.
  std::vector<int> faces_of(static_cast<std::size_t>(mesh.vertex_count()), 0);
  for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) {
    for (int k = 0; k < 3; ++k) ++faces_of[mesh.triangles(t, k)];
  }
  for (int j = 0; j < mesh.vertex_count(); ++j) {
    if (faces_of[j] == 1) EXPECT_LT(nearest_vertex_distance(outline, mesh.points.row(j).transpose()), 1e-12) << j;
  }
}

TEST_P(EveryDomain, TessellationIsAnUnfoldedMeshOfTheDomain) {
  const Mesh& mesh = GetParam();
  const int rate = 8;
  const ShapeDomain domain = make_domain(mesh, InterpolationMode::Exact, rate);
  const Points2& points = domain.tessellation_points();
  const Triangles& triangles = domain.tessellation_triangles();
  const int faces = static_cast<int>(mesh.triangles.rows());
  const int boundary_sides = static_cast<int>(domain.outline().rows()) / rate;
  const int edges = (3 * faces + boundary_sides) / 2;
  EXPECT_EQ(triangles.rows(), faces * rate * rate);
  EXPECT_EQ(points.rows(), mesh.vertex_count() + edges * (rate - 1) + faces * (rate - 1) * (rate - 2) / 2);
  EXPECT_EQ(domain.folded_triangle_count(), 0);
  EXPECT_GE(triangles.minCoeff(), 0);
  EXPECT_LT(triangles.maxCoeff(), points.rows());
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    const Eigen::Vector2d a = points.row(triangles(t, 0)), b = points.row(triangles(t, 1));
    const Eigen::Vector2d c = points.row(triangles(t, 2));
    EXPECT_GT((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x(), 0.0) << "tessellation triangle " << t;
  }
}

// least_area_ratio() from the tessellation alone: the rate^2 triangles of each control face come in
// face order, each a 1 / rate^2 share of its face.
double least_area_ratio_of_tessellation(const ShapeDomain& domain) {
  const Points2& points = domain.tessellation_points();
  const Triangles& triangles = domain.tessellation_triangles();
  const int rate = domain.tessellation_rate();
  auto area = [](const Points2& p, const Triangles& t, Eigen::Index row) {
    const Eigen::Vector2d a = p.row(t(row, 0)), b = p.row(t(row, 1)), c = p.row(t(row, 2));
    return 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
  };
  double least = std::numeric_limits<double>::infinity();
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    const double face_area = area(domain.keyframe_points(), domain.surface().triangles(), t / (rate * rate));
    least = std::min(least, area(points, triangles, t) * rate * rate / face_area);
  }
  return least;
}

TEST_P(EveryDomain, LeastAreaRatioIsPositiveWhereTheDomainDoesNotFoldAndMatchesTheTessellation) {
  for (int rate : {4, 8}) {
    const ShapeDomain domain = make_domain(GetParam(), InterpolationMode::Exact, rate);
    EXPECT_GT(domain.least_area_ratio(), 0.0);
    EXPECT_LE(domain.least_area_ratio(), 1.0 + 1e-9) << "some triangle is at most its share";
    EXPECT_NEAR(domain.least_area_ratio(), least_area_ratio_of_tessellation(domain), 1e-12) << "rate " << rate;
  }
}

TEST_P(EveryDomain, Deterministic) {
  const ShapeDomain a = make_domain(GetParam()), b = make_domain(GetParam());
  EXPECT_EQ(a.tessellation_points(), b.tessellation_points());
  for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.3, 0.2), Eigen::Vector2d(7.0, -3.0)}) {
    const ShapeDomain::Location la = a.locate(x), lb = b.locate(x);
    EXPECT_EQ(la.face, lb.face);
    EXPECT_EQ(la.u, lb.u);
    EXPECT_EQ(la.v, lb.v);
    EXPECT_EQ(la.point, lb.point);
  }
}

INSTANTIATE_TEST_SUITE_P(ShapeDomain, EveryDomain, testing::ValuesIn(control_meshes()),
                         [](const testing::TestParamInfo<Mesh>& info) { return info.param.name; });

// The LLE layout of the shared horse poses (rounded) and its Delaunay triangles: slivers along the
// hull (angles down to 1 degree) make the limit map fold over itself. Locating still inverts the map,
// and keyframe points still give exactly their keyframe.
TEST(ShapeDomainFolds, KeyframesSurviveAFoldedDomain) {
  Points2 points(11, 2);
  points << -1.0584, 0.0000, 0.7543, 0.9942, -0.5756, 0.0186, 1.0176, -1.1326, 0.2311, 0.6935, 0.1435, -0.1532,
      0.9119, -0.9318, -1.0543, -0.6268, -0.5689, -0.4303, 0.3038, 0.9389, -0.1049, 0.6294;
  Triangles triangles(15, 3);
  triangles << 0, 2, 10, 0, 7, 8, 0, 8, 2, 0, 10, 9, 1, 4, 5, 1, 5, 6, 1, 6, 3, 1, 9, 4, 2, 5, 10, 2, 8, 5, 3, 6, 8, 3,
      8, 7, 4, 9, 10, 4, 10, 5, 5, 8, 6;
  for (const InterpolationMode mode : {InterpolationMode::Exact, InterpolationMode::Progressive}) {
    const ShapeDomain domain = make_domain({"horse_layout", points, triangles}, mode);
    EXPECT_GT(domain.folded_triangle_count(), 0) << "this layout's domain folds";
    EXPECT_LT(domain.least_area_ratio(), 0.0);
    EXPECT_NEAR(domain.least_area_ratio(), least_area_ratio_of_tessellation(domain), 1e-12);
    for (int j = 0; j < 11; ++j) {
      const auto [face, u, v] = domain.surface().vertex_location(j);
      const Eigen::VectorXd expected = weights_of(domain.surface(), face, u, v);  // e_j in exact mode
      EXPECT_LT((domain.weights_at(domain.point(face, u, v)) - expected).cwiseAbs().maxCoeff(), 1e-9) << j;
    }
    std::mt19937 random(17);
    for (int sample = 0; sample < 300; ++sample) {
      const auto [face, u, v] = random_location(domain.surface(), random);
      const Eigen::Vector2d x = domain.point(face, u, v);
      const ShapeDomain::Location location = domain.locate(x);
      EXPECT_TRUE(location.inside);
      EXPECT_LT((location.point - x).norm(), 1e-9);
      EXPECT_NEAR(domain.weights_at(x).sum(), 1.0, 1e-10);
    }
  }
}

TEST(ShapeDomainEdges, LocatesAPointOnASharedSideToRounding) {
  // Found by the locate fuzzer: a square with a fifth point inside, the query at the centre, which
  // lies on the side 2-4 that two control faces share. Newton crossed that side back and forth, stopped after
  // its crossings with the point matched to 1e-9 of the domain size only, and called it inside.
  for (const double size : {1.0, 2211.7664941176472}) {
    Points2 points(5, 2);
    points << -1, -1, 1, -1, 1, 1, -1, 1, -0.75, -0.75;
    points *= size;
    Triangles triangles(4, 3);  // the Delaunay triangulation: a fan around the fifth point
    triangles << 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4;
    for (const int rate : {2, 6, 16}) {
      const ShapeDomain domain(LoopSurface(5, triangles), points, rate);
      for (const Eigen::Vector2d& unit : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(3.6e-217, -4.4e-193),
                                          Eigen::Vector2d(0.3, 0.3)}) {
        const Eigen::Vector2d x = unit * size;
        const ShapeDomain::Location location = domain.locate(x);
        EXPECT_TRUE(location.inside);
        EXPECT_LT((location.point - x).norm(), 1e-12 * size) << "size " << size << ", rate " << rate << ", at " << x.transpose();
      }
    }
  }
}

TEST(ShapeDomainErrors, RefusesPointsTooLargeToComputeWithNamingThem) {
  const Mesh mesh = mesh_named("fan5");
  const LoopSurface surface(mesh.vertex_count(), mesh.triangles);
  expect_invalid([&] { ShapeDomain(surface, 1e200 * mesh.points); },
                       {"keyframe_points row", "too large to compute with"});
  const ShapeDomain domain(surface, mesh.points);
  expect_invalid([&] { domain.locate(Eigen::Vector2d(1e150, -1e150)); },
                       {"(1e+150, -1e+150)", "too far to snap to its outline"});
  expect_invalid([&] { domain.weights_at(Eigen::Vector2d(0.0, 1e12)); }, {"too far to snap"});
}

TEST(ShapeDomainErrors, FarPointsWithinTheBoundSnapToTheNearestOutlinePoint) {
  const ShapeDomain domain = make_domain(mesh_named("fan5"));
  const Points2 outline = domain.outline();
  const Eigen::Vector2d centre = outline.colwise().mean();
  const double radius = (outline.rowwise() - centre.transpose()).rowwise().norm().maxCoeff();
  for (int i = 0; i < 16; ++i) {
    const double angle = 2.0 * M_PI * (i + 0.37) / 16.0;
    const Eigen::Vector2d x = centre + 1e5 * radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    const ShapeDomain::Location location = domain.locate(x);
    EXPECT_FALSE(location.inside);
    EXPECT_LE((x - location.point).norm(), nearest_vertex_distance(outline, x) + 1e-9 * radius) << "angle " << angle;
  }
}

TEST(ShapeDomainErrors, RejectsBadInput) {
  const Mesh mesh = mesh_named("fan5");
  const LoopSurface surface(mesh.vertex_count(), mesh.triangles);
  EXPECT_THROW(ShapeDomain(surface, mesh.points.topRows(5)), std::invalid_argument) << "rows";
  Points2 not_finite = mesh.points;
  not_finite(2, 1) = std::nan("");
  EXPECT_THROW(ShapeDomain(surface, not_finite), std::invalid_argument);
  EXPECT_THROW(ShapeDomain(surface, mesh.points, 0), std::invalid_argument);
  EXPECT_THROW(ShapeDomain(surface, mesh.points, 257), std::invalid_argument);
  Points2 mirrored = mesh.points;
  mirrored.col(0) *= -1.0;  // every triangle clockwise
  EXPECT_THROW(ShapeDomain(surface, mirrored), std::invalid_argument);
  // Two triangles meeting at one vertex: the boundary passes twice through it, not a disk.
  Triangles bow_tie(2, 3);
  bow_tie << 0, 1, 2, 0, 3, 4;
  Points2 bow_tie_points(5, 2);
  bow_tie_points << 0, 0, 1, 0, 1, 1, -1, 0, -1, -1;
  EXPECT_THROW(ShapeDomain(LoopSurface(5, bow_tie), bow_tie_points), std::invalid_argument);
  const ShapeDomain domain(surface, mesh.points);
  EXPECT_THROW(domain.locate(Eigen::Vector2d(std::nan(""), 0.0)), std::invalid_argument);
  EXPECT_THROW(domain.weights_at(Eigen::Vector2d(0.0, std::numeric_limits<double>::infinity())), std::invalid_argument);
  EXPECT_THROW(domain.point(mesh.triangles.rows(), 0.1, 0.1), std::invalid_argument);
}

TEST(ShapeDomainCopies, ShareTheSurfaceSafely) {
  const Mesh mesh = mesh_named("scattered_ten");
  std::unique_ptr<LoopSurface> surface = std::make_unique<LoopSurface>(mesh.vertex_count(), mesh.triangles);
  const ShapeDomain domain(*surface, mesh.points);
  surface.reset();  // the domain keeps its own (shared) copy
  const ShapeDomain copy = domain;
  const Eigen::VectorXd weights = copy.weights_at(mesh.points.row(8).transpose());
  EXPECT_LT((weights - Eigen::VectorXd::Unit(10, 8)).cwiseAbs().maxCoeff(), 1e-9);
}

}  // namespace
}  // namespace shape_manifold::test
