// LoopSurface: interpolation of the keyframes, partition of unity, continuity across control edges,
// agreement with dense subdivision by OpenSubdiv's own refiner, progressive interpolation (paper eq (3))
// and input checks, over control meshes of every kind the layout produces. The control meshes are
// shared with shape_domain_test.cpp (same executable).

#include "shape_manifold/loop_surface.h"
#include "shape_manifold/shape_layout.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace shape_manifold::test {

namespace {

/// A control mesh as the layout makes it: keyframe points in the plane and counter-clockwise triangles.
struct ControlMesh {
  std::string name;
  Points2 points;
  Triangles triangles;
  int vertex_count() const { return static_cast<int>(points.rows()); }
};

Triangles triangles_from(const std::vector<std::array<int, 3>>& list) {
  Triangles triangles(static_cast<Eigen::Index>(list.size()), 3);
  for (std::size_t t = 0; t < list.size(); ++t) {
    for (int k = 0; k < 3; ++k) triangles(static_cast<Eigen::Index>(t), k) = list[t][k];
  }
  return triangles;
}

ControlMesh single_triangle() {
  Points2 points(3, 2);
  points << 0.0, 0.0, 1.0, 0.0, 0.3, 0.9;
  return {"single_triangle", points, triangles_from({{0, 1, 2}})};
}

/// Interior vertex 0 of the given valence, its ring (slightly irregular radii) on the boundary.
ControlMesh fan(int valence) {
  Points2 points(valence + 1, 2);
  points.row(0) << 0.05, -0.03;
  std::vector<std::array<int, 3>> triangles;
  for (int i = 0; i < valence; ++i) {
    const double angle = 2.0 * M_PI * i / valence, radius = 1.0 + 0.1 * std::sin(3.0 * i + 1.0);
    points.row(i + 1) << radius * std::cos(angle), radius * std::sin(angle);
    triangles.push_back({0, 1 + i, 1 + (i + 1) % valence});
  }
  return {"fan" + std::to_string(valence), points, triangles_from(triangles)};
}

/// The Delaunay triangulation of 10 scattered points (computed once, by brute force over empty
/// circumcircles): interior vertices 1 (valence 4), 8 and 9 (valence 6), a sliver on the hull.
ControlMesh scattered_ten() {
  Points2 points(10, 2);
  points << 0.0, 0.0, 1.0, 0.25, 1.9, -0.2, 2.6, 0.6, 2.3, 1.7, 1.4, 2.3, 0.3, 2.0, -0.5, 1.1, 0.9, 1.0, 1.7, 0.9;
  return {"scattered_ten", points,
          triangles_from({{0, 2, 1}, {0, 1, 8}, {0, 8, 7}, {1, 2, 9}, {1, 9, 8}, {2, 3, 9}, {3, 4, 9}, {4, 5, 9},
                          {5, 6, 8}, {5, 8, 9}, {6, 7, 8}})};
}

/// A convex heptagon fanned from vertex 0: every vertex on the boundary, vertex 0 on five faces.
ControlMesh boundary_only() {
  Points2 points(7, 2);
  std::vector<std::array<int, 3>> triangles;
  for (int i = 0; i < 7; ++i) {
    const double angle = 2.0 * M_PI * i / 7.0;
    points.row(i) << 1.2 * std::cos(angle), std::sin(angle);
    if (i >= 1 && i <= 5) triangles.push_back({0, i, i + 1});
  }
  return {"boundary_only", points, triangles_from(triangles)};
}

/// The vertices of a triangular lattice within hexagonal distance `radius` of the origin: every
/// vertex closer than `radius` is interior of valence 6, so faces away from the rim are regular patches.
ControlMesh regular_lattice(int radius) {
  std::map<std::pair<int, int>, int> index;  // axial lattice coordinates (a, b) -> vertex
  std::vector<Eigen::Vector2d> positions;
  auto hex_distance = [](int a, int b) { return std::max({std::abs(a), std::abs(b), std::abs(a + b)}); };
  for (int a = -radius; a <= radius; ++a) {
    for (int b = -radius; b <= radius; ++b) {
      if (hex_distance(a, b) > radius) continue;
      index[{a, b}] = static_cast<int>(positions.size());
      positions.emplace_back(a + 0.5 * b, std::sqrt(3.0) / 2.0 * b);
    }
  }
  std::vector<std::array<int, 3>> triangles;
  for (const auto& [ab, vertex] : index) {
    const auto [a, b] = ab;
    const auto right = index.find({a + 1, b}), up = index.find({a, b + 1}), up_left = index.find({a - 1, b + 1});
    if (right != index.end() && up != index.end()) triangles.push_back({vertex, right->second, up->second});
    if (up != index.end() && up_left != index.end()) triangles.push_back({vertex, up->second, up_left->second});
  }
  Points2 points(static_cast<Eigen::Index>(positions.size()), 2);
  for (std::size_t v = 0; v < positions.size(); ++v) points.row(static_cast<Eigen::Index>(v)) = positions[v];
  return {"regular_lattice" + std::to_string(radius), points, triangles_from(triangles)};
}

std::vector<ControlMesh> all_control_meshes() {
  std::vector<ControlMesh> meshes{single_triangle()};
  for (int valence = 3; valence <= 8; ++valence) meshes.push_back(fan(valence));
  meshes.push_back(scattered_ten());
  meshes.push_back(boundary_only());
  meshes.push_back(regular_lattice(3));
  return meshes;
}

std::string mesh_name(const testing::TestParamInfo<ControlMesh>& info) { return info.param.name; }

}  // namespace

/// The control meshes, for shape_domain_test.cpp (which declares this; a standard type keeps the two
/// files free of a shared class definition).
std::vector<std::tuple<std::string, Points2, Triangles>> shared_control_meshes() {
  std::vector<std::tuple<std::string, Points2, Triangles>> meshes;
  for (const ControlMesh& mesh : all_control_meshes()) meshes.emplace_back(mesh.name, mesh.points, mesh.triangles);
  return meshes;
}

namespace {

using Weights = Eigen::VectorXd;

Weights weights_of(const LoopSurface& surface, int face, double u, double v) {
  Weights weights;
  surface.evaluate(face, u, v, weights);
  return weights;
}

/// Uniform random parameters in the triangle u, v >= 0, u + v <= 1.
Eigen::Vector2d random_parameter(std::mt19937& random) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double u = unit(random), v = unit(random);
  if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
  return {u, v};
}

/// Parameter at t along side k of a face (Bfr's TRI parameterisation, see loop_surface.h).
Eigen::Vector2d on_side(int side, double t) {
  if (side == 0) return {t, 0.0};
  if (side == 1) return {1.0 - t, t};
  return {0.0, 1.0 - t};
}

class EveryControlMesh : public testing::TestWithParam<ControlMesh> {};

TEST_P(EveryControlMesh, PassesThroughEveryKeyframe) {
  const ControlMesh& mesh = GetParam();
  const LoopSurface surface(mesh.vertex_count(), mesh.triangles);
  EXPECT_LT(surface.interpolation_residual(), 1e-12);
  for (int j = 0; j < mesh.vertex_count(); ++j) {
    const auto [face, u, v] = surface.vertex_location(j);
    const Weights weights = weights_of(surface, face, u, v);
    EXPECT_LT((weights - Weights::Unit(mesh.vertex_count(), j)).cwiseAbs().maxCoeff(), 1e-9) << "keyframe " << j;
    EXPECT_EQ(mesh.triangles(face, u == 1.0 ? 1 : v == 1.0 ? 2 : 0), j) << "vertex_location is a corner of j";
  }
}

TEST_P(EveryControlMesh, WeightsArePartitionOfUnity) {
  const ControlMesh& mesh = GetParam();
  for (const InterpolationMode mode : {InterpolationMode::Exact, InterpolationMode::Progressive}) {
    const LoopSurface surface(mesh.vertex_count(), mesh.triangles, {mode, 5});
    EXPECT_LT((surface.limit_matrix().rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
    EXPECT_LT((surface.control_matrix().rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-10);
    std::mt19937 random(7);
    Weights weights, du, dv;
    for (int sample = 0; sample < 200; ++sample) {
      const int face = static_cast<int>(random() % surface.face_count());
      const Eigen::Vector2d uv = random_parameter(random);
      surface.evaluate(face, uv.x(), uv.y(), weights, &du, &dv);
      ASSERT_EQ(weights.size(), mesh.vertex_count());
      EXPECT_NEAR(weights.sum(), 1.0, 1e-10);
      EXPECT_NEAR(du.sum(), 0.0, 1e-9);
      EXPECT_NEAR(dv.sum(), 0.0, 1e-9);
    }
  }
}

TEST_P(EveryControlMesh, ContinuousAcrossSharedEdges) {
  const ControlMesh& mesh = GetParam();
  const LoopSurface surface(mesh.vertex_count(), mesh.triangles);
  std::map<std::pair<int, int>, std::pair<int, int>> directed_sides;  // (a, b) -> (face, side)
  for (int f = 0; f < surface.face_count(); ++f) {
    for (int k = 0; k < 3; ++k) directed_sides[{mesh.triangles(f, k), mesh.triangles(f, (k + 1) % 3)}] = {f, k};
  }
  int shared = 0;
  for (const auto& [edge, face_side] : directed_sides) {
    const auto twin = directed_sides.find({edge.second, edge.first});
    if (twin == directed_sides.end()) continue;
    ++shared;
    const auto [f, k] = face_side;
    const auto [g, l] = twin->second;
    for (int i = 0; i <= 10; ++i) {
      const double t = i / 10.0;
      const Eigen::Vector2d here = on_side(k, t), there = on_side(l, 1.0 - t);  // g runs the edge backwards
      Weights w_f, du_f, dv_f, w_g, du_g, dv_g;
      surface.evaluate(f, here.x(), here.y(), w_f, &du_f, &dv_f);
      surface.evaluate(g, there.x(), there.y(), w_g, &du_g, &dv_g);
      EXPECT_LT((w_f - w_g).cwiseAbs().maxCoeff(), 1e-12) << "edge " << edge.first << "-" << edge.second << " t " << t;
      // The derivative along the edge agrees too (with the sign of the reversed direction).
      const Eigen::Vector2d direction_f = on_side(k, 1.0) - on_side(k, 0.0);
      const Eigen::Vector2d direction_g = on_side(l, 1.0) - on_side(l, 0.0);
      const Weights along_f = direction_f.x() * du_f + direction_f.y() * dv_f;
      const Weights along_g = direction_g.x() * du_g + direction_g.y() * dv_g;
      EXPECT_LT((along_f + along_g).cwiseAbs().maxCoeff(), 1e-9)
          << "tangent, edge " << edge.first << "-" << edge.second;
    }
  }
  EXPECT_EQ(shared > 0, surface.face_count() > 1);
}

TEST_P(EveryControlMesh, Deterministic) {
  const ControlMesh& mesh = GetParam();
  const LoopSurface a(mesh.vertex_count(), mesh.triangles), b(mesh.vertex_count(), mesh.triangles);
  EXPECT_EQ(a.control_matrix(), b.control_matrix());
  EXPECT_EQ(weights_of(a, 0, 0.2, 0.3), weights_of(b, 0, 0.2, 0.3));
}

INSTANTIATE_TEST_SUITE_P(LoopSurface, EveryControlMesh, testing::ValuesIn(all_control_meshes()), mesh_name);

// OpenSubdiv's limit masks (sdc/loopScheme.h), which B follows: Loop's interior mask, the B-spline
// crease mask (1/6, 2/3, 1/6) at every boundary vertex of two or more faces, whatever its valence,
// and the corner mask at single-face boundary vertices.
TEST(LoopSurfaceLimitMasks, InteriorBoundaryAndCornerMasks) {
  for (int valence = 3; valence <= 8; ++valence) {
    const ControlMesh mesh = fan(valence);
    const Eigen::MatrixXd limit = LoopSurface(mesh.vertex_count(), mesh.triangles).limit_matrix();
    const double beta = 0.375 + 0.25 * std::cos(2.0 * M_PI / valence);
    const double gamma = (0.625 - beta * beta) / valence;
    const double neighbour = 1.0 / (valence + 3.0 / (8.0 * gamma));
    EXPECT_NEAR(limit(0, 0), 1.0 - valence * neighbour, 1e-12) << "valence " << valence;
    for (int i = 1; i <= valence; ++i) EXPECT_NEAR(limit(0, i), neighbour, 1e-12);
    // Ring vertex 1: boundary neighbours are 2 and valence (the ring), the centre is not in its mask.
    EXPECT_NEAR(limit(1, 1), 2.0 / 3.0, 1e-12);
    EXPECT_NEAR(limit(1, 2), 1.0 / 6.0, 1e-12);
    EXPECT_NEAR(limit(1, valence), 1.0 / 6.0, 1e-12);
    EXPECT_NEAR(limit(1, 0), 0.0, 1e-12);
  }
  const ControlMesh heptagon = boundary_only();
  const Eigen::MatrixXd limit = LoopSurface(heptagon.vertex_count(), heptagon.triangles).limit_matrix();
  EXPECT_NEAR(limit(1, 1), 1.0, 1e-12) << "vertex 1 is on one face only: a corner";
  EXPECT_NEAR(limit(6, 6), 1.0, 1e-12);
  EXPECT_NEAR(limit(0, 0), 2.0 / 3.0, 1e-12) << "boundary vertex 0 of valence 6 keeps the B-spline mask";
  EXPECT_NEAR(limit(0, 1), 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(limit(0, 6), 1.0 / 6.0, 1e-12);
  const ControlMesh triangle = single_triangle();
  const Eigen::MatrixXd corners = LoopSurface(3, triangle.triangles).limit_matrix();
  EXPECT_LT((corners - Eigen::MatrixXd::Identity(3, 3)).cwiseAbs().maxCoeff(), 1e-15)
      << "a single triangle's corners are all interpolated";
}

/// Values with OpenSubdiv's primvar interface, for uniform refinement of random data.
struct Value3 {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  void Clear() { value.setZero(); }
  void AddWithWeight(const Value3& source, double weight) { value += weight * source.value; }
};

/// Uniform refinement to `levels` levels of the control points M Q with OpenSubdiv's own refiner;
/// returns, per level, the largest distance of (a) the refined original vertices from Q_j and (b) the
/// refined level-1 edge midpoints from the limit surface evaluated at the side midpoints.
std::vector<std::array<double, 2>> refinement_errors(const ControlMesh& mesh, const Eigen::MatrixXd& keyframes,
                                                     int levels) {
  using Factory = OpenSubdiv::Far::TopologyRefinerFactory<OpenSubdiv::Far::TopologyDescriptor>;
  const LoopSurface surface(mesh.vertex_count(), mesh.triangles);
  const std::vector<int> sizes(static_cast<std::size_t>(mesh.triangles.rows()), 3);
  OpenSubdiv::Far::TopologyDescriptor descriptor;
  descriptor.numVertices = mesh.vertex_count();
  descriptor.numFaces = static_cast<int>(mesh.triangles.rows());
  descriptor.numVertsPerFace = sizes.data();
  descriptor.vertIndicesPerFace = mesh.triangles.data();
  OpenSubdiv::Sdc::Options rules;
  rules.SetVtxBoundaryInterpolation(OpenSubdiv::Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  std::unique_ptr<OpenSubdiv::Far::TopologyRefiner> refiner(
      Factory::Create(descriptor, Factory::Options(OpenSubdiv::Sdc::SCHEME_LOOP, rules)));
  refiner->RefineUniform(OpenSubdiv::Far::TopologyRefiner::UniformOptions(levels));

  const Eigen::MatrixXd control_points = surface.control_matrix() * keyframes;
  std::vector<std::vector<Value3>> level_values(static_cast<std::size_t>(levels + 1));
  for (int j = 0; j < mesh.vertex_count(); ++j) level_values[0].push_back({control_points.row(j).transpose()});
  const OpenSubdiv::Far::PrimvarRefinerReal<double> primvars(*refiner);
  for (int level = 1; level <= levels; ++level) {
    level_values[level].resize(static_cast<std::size_t>(refiner->GetLevel(level).GetNumVertices()));
    primvars.Interpolate(level, level_values[level - 1], level_values[level]);
  }
  // Level-1 midpoints of the control edges, each with the limit point at its side's midpoint.
  struct Tracked {
    int vertex;
    Eigen::Vector3d limit;
  };
  std::vector<Tracked> originals, midpoints;
  for (int j = 0; j < mesh.vertex_count(); ++j) originals.push_back({j, keyframes.row(j).transpose()});
  for (int f = 0; f < surface.face_count(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int edge = refiner->GetLevel(0).FindEdge(mesh.triangles(f, k), mesh.triangles(f, (k + 1) % 3));
      const Eigen::Vector2d uv = on_side(k, 0.5);
      const Eigen::Vector3d limit = keyframes.transpose() * weights_of(surface, f, uv.x(), uv.y());
      midpoints.push_back({refiner->GetLevel(0).GetEdgeChildVertex(edge), limit});
    }
  }
  auto follow = [&](std::vector<Tracked>& points, int level) {
    for (Tracked& tracked : points) tracked.vertex = refiner->GetLevel(level - 1).GetVertexChildVertex(tracked.vertex);
  };
  auto largest_error = [&](const std::vector<Tracked>& points, int level) {
    double error = 0.0;
    for (const Tracked& tracked : points) {
      error = std::max(error, (level_values[level][tracked.vertex].value - tracked.limit).norm());
    }
    return error;
  };
  std::vector<std::array<double, 2>> errors;
  for (int level = 1; level <= levels; ++level) {
    follow(originals, level);
    if (level > 1) follow(midpoints, level);  // the midpoints appear at level 1
    errors.push_back({largest_error(originals, level), largest_error(midpoints, level)});
  }
  return errors;
}

TEST(LoopSurfaceAgainstRefinement, DenseSubdivisionConvergesToTheEvaluatedSurface) {
  std::mt19937 random(11);
  std::normal_distribution<double> normal;
  for (const ControlMesh& mesh : {scattered_ten(), fan(5), fan(3), boundary_only()}) {
    Eigen::MatrixXd keyframes(mesh.vertex_count(), 3);
    for (Eigen::Index i = 0; i < keyframes.size(); ++i) keyframes.data()[i] = normal(random);
    const std::vector<std::array<double, 2>> errors = refinement_errors(mesh, keyframes, 7);
    // Refined points approach their limit by the subdominant eigenvalue 1/4 of the refinement per level.
    for (std::size_t level = 1; level < errors.size(); ++level) {
      for (int kind = 0; kind < 2; ++kind) {
        EXPECT_LT(errors[level][kind], 0.3 * errors[level - 1][kind])
            << mesh.name << " level " << level + 1 << (kind ? " midpoints" : " keyframes");
      }
    }
    EXPECT_LT(errors.back()[0], 1e-3) << mesh.name;
    EXPECT_LT(errors.back()[1], 1e-3) << mesh.name;
  }
}

TEST(LoopSurfaceProgressive, ResidualIsThePowerOfIMinusB) {
  const ControlMesh mesh = scattered_ten();
  const int n = mesh.vertex_count();
  const Eigen::MatrixXd limit = LoopSurface(n, mesh.triangles).limit_matrix();
  const Eigen::MatrixXd contraction = Eigen::MatrixXd::Identity(n, n) - limit;
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd keyframes(n, 4);
  for (Eigen::Index i = 0; i < keyframes.size(); ++i) keyframes.data()[i] = normal(random);
  double previous = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd power = contraction;  // (I - B)^(T+1)
  for (int steps = 0; steps <= 12; ++steps, power = contraction * power) {
    const LoopSurface surface(n, mesh.triangles, {InterpolationMode::Progressive, steps});
    const Eigen::MatrixXd residual = keyframes - surface.limit_matrix() * surface.control_matrix() * keyframes;
    EXPECT_LT((residual - power * keyframes).cwiseAbs().maxCoeff(), 1e-12) << "T = " << steps;
    EXPECT_NEAR(surface.interpolation_residual(), power.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(surface.interpolation_residual(), previous) << "T = " << steps;
    previous = surface.interpolation_residual();
  }
  const LoopSurface converged(n, mesh.triangles, {InterpolationMode::Progressive, 200});
  EXPECT_LT((converged.control_matrix() - limit.inverse()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(LoopSurface(n, mesh.triangles, {InterpolationMode::Progressive, 5}).interpolation_residual(), 1e-3)
      << "the paper's T = 5 leaves a visible residual";
}

TEST(LoopSurfaceProgressive, ZeroStepsIsTheApproximatingSurface) {
  const ControlMesh mesh = fan(5);
  const LoopSurface surface(mesh.vertex_count(), mesh.triangles, {InterpolationMode::Progressive, 0});
  EXPECT_EQ(surface.control_matrix(), Eigen::MatrixXd::Identity(mesh.vertex_count(), mesh.vertex_count()));
}

TEST(LoopSurfaceErrors, RejectsBadControlMeshes) {
  const Triangles one = triangles_from({{0, 1, 2}});
  EXPECT_THROW(LoopSurface(2, triangles_from({{0, 1, 1}})), std::invalid_argument);
  EXPECT_THROW(LoopSurface(3, Triangles(0, 3)), std::invalid_argument);
  EXPECT_THROW(LoopSurface(3, triangles_from({{0, 1, 3}})), std::invalid_argument) << "index out of range";
  EXPECT_THROW(LoopSurface(3, triangles_from({{0, 1, -1}})), std::invalid_argument);
  EXPECT_THROW(LoopSurface(3, triangles_from({{0, 1, 1}})), std::invalid_argument) << "repeated corner";
  EXPECT_THROW(LoopSurface(4, one), std::invalid_argument) << "vertex 3 on no triangle";
  EXPECT_THROW(LoopSurface(4, triangles_from({{0, 1, 2}, {0, 1, 3}})), std::invalid_argument) << "orientation";
  EXPECT_THROW(LoopSurface(5, triangles_from({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}})), std::invalid_argument)
      << "edge of three triangles";
  EXPECT_THROW(LoopSurface(3, one, {InterpolationMode::Progressive, -1}), std::invalid_argument);
}

TEST(LoopSurfaceErrors, RejectsBadParameters) {
  const LoopSurface surface(3, triangles_from({{0, 1, 2}}));
  Weights weights;
  EXPECT_THROW(surface.evaluate(1, 0.2, 0.2, weights), std::invalid_argument);
  EXPECT_THROW(surface.evaluate(-1, 0.2, 0.2, weights), std::invalid_argument);
  EXPECT_THROW(surface.evaluate(0, -0.1, 0.2, weights), std::invalid_argument);
  EXPECT_THROW(surface.evaluate(0, 0.2, -0.1, weights), std::invalid_argument);
  EXPECT_THROW(surface.evaluate(0, 0.6, 0.5, weights), std::invalid_argument);
  EXPECT_THROW(surface.evaluate(0, std::nan(""), 0.5, weights), std::invalid_argument);
  EXPECT_NO_THROW(surface.evaluate(0, 0.5, 0.5 + 1e-14, weights)) << "rounding of a computed side point";
  EXPECT_THROW(surface.vertex_location(3), std::invalid_argument);
}

}  // namespace
}  // namespace shape_manifold::test
