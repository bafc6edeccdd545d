#include "solvers/position_solver.h"

#include "core/local_triangles.h"
#include "solvers/frame_solver.h"
#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_reconstruction.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <random>
#include <vector>

namespace shape_manifold::test {
namespace {

using detail::Frames;

const double kScale = ReconstructionOptions().misfit_scale;

class PositionSolverTest : public ::testing::TestWithParam<MeshFamily> {};

// The triangles' local shapes from the pose's own lengths, and the frames that turn each onto the pose.
struct ExactInput {
  detail::LocalTriangles local;
  Frames frames;
};

ExactInput exact_input(const MeshTopology& topology, const Points& pose) {
  ExactInput input{detail::build_local_triangles(topology, mesh_features(topology, pose).tail(topology.edge_count()), 1e-4), {}};
  const auto& triangles = topology.triangles();
  for (int t = 0; t < topology.triangle_count(); ++t) {
    Eigen::Matrix3d local, target;
    for (int k = 0; k < 3; ++k) {
      local.col(k) = Eigen::Vector3d(input.local.corners(t, 2 * k), input.local.corners(t, 2 * k + 1), 0.0);
      target.col(k) = pose.row(triangles(t, k)).transpose();
    }
    const Eigen::Matrix3d centred_local = local.colwise() - local.rowwise().mean();
    const Eigen::Matrix3d centred_target = target.colwise() - target.rowwise().mean();
    input.frames.push_back(detail::nearest_rotation(centred_target * centred_local.transpose()));
  }
  return input;
}

// Triangles with a corner within one edge of `centre`: a small patch.
std::vector<char> patch_around(const MeshTopology& topology, int centre) {
  std::vector<char> near_centre(topology.vertex_count(), 0), patch(topology.triangle_count(), 0);
  near_centre[centre] = 1;
  for (int e = 0; e < topology.edge_count(); ++e) {
    const int a = topology.edges()(e, 0), b = topology.edges()(e, 1);
    if (a == centre || b == centre) near_centre[a] = near_centre[b] = 1;
  }
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) patch[t] |= near_centre[topology.triangles()(t, k)];
  }
  return patch;
}

// The vertex on most triangles: the middle of a patch that leaves a far side on every family.
int busiest_vertex(const MeshTopology& topology) {
  std::vector<int> count(topology.vertex_count(), 0);
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) ++count[topology.triangles()(t, k)];
  }
  return static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
}

// Largest |side of `positions` - side of `pose`| over the pose's mean side length, over the edges with no
// end in `near` (sides compare shapes whatever the pieces' translations).
double far_side_error(const MeshTopology& topology, const Points& positions, const Points& pose, const std::vector<char>& near) {
  double worst = 0.0;
  for (int e = 0; e < topology.edge_count(); ++e) {
    const int a = topology.edges()(e, 0), b = topology.edges()(e, 1);
    if (near[a] || near[b]) continue;
    worst = std::max(worst, ((positions.row(b) - positions.row(a)) - (pose.row(b) - pose.row(a))).norm());
  }
  return worst / mean_edge_length(topology, pose);
}

TEST_P(PositionSolverTest, ExactFramesRebuildThePoseWhateverTheReference) {
  const MeshTopology topology = GetParam().mesh.topology();
  const Points& pose = GetParam().mesh.positions;
  const ExactInput input = exact_input(topology, pose);
  const detail::PositionSolver solver(topology);
  std::mt19937 random(5);
  const Points reference = jittered(0.5 * pose, 0.2, random);
  const Points positions = solver.solve(input.local, input.frames, reference, Eigen::VectorXd::Ones(topology.triangle_count()), kScale);
  EXPECT_LT(far_side_error(topology, positions, pose, std::vector<char>(topology.vertex_count(), 0)), 1e-12);
}

// Vertices within `rings` edges of a patch triangle.
std::vector<char> around(const MeshTopology& topology, const std::vector<char>& patch, int rings) {
  std::vector<char> near(topology.vertex_count(), 0);
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) near[topology.triangles()(t, k)] |= patch[t];
  }
  for (int ring = 0; ring < rings; ++ring) {
    std::vector<char> grown = near;
    for (int e = 0; e < topology.edge_count(); ++e) {
      const int a = topology.edges()(e, 0), b = topology.edges()(e, 1);
      if (near[a] || near[b]) grown[a] = grown[b] = 1;
    }
    near = grown;
  }
  return near;
}

// The pose on `near` vertices, a copy jittered by a fiftieth of an edge elsewhere: a reference as good as a
// trusted vertex blend, exact only where the frames are wrong.
Points right_only_on(const MeshTopology& topology, const Points& pose, const std::vector<char>& near) {
  std::mt19937 random(3);
  Points reference = jittered(pose, 0.02 * mean_edge_length(topology, pose), random);
  for (int v = 0; v < topology.vertex_count(); ++v) {
    if (near[v]) reference.row(v) = pose.row(v);
  }
  return reference;
}

TEST_P(PositionSolverTest, TrianglesThatCannotFitLeanOnATrustedReferenceAndSpareTheRest) {
  const MeshTopology topology = GetParam().mesh.topology();
  const Points& pose = GetParam().mesh.positions;
  ExactInput input = exact_input(topology, pose);
  const std::vector<char> patch = patch_around(topology, busiest_vertex(topology));
  std::mt19937 random(7);
  for (int t = 0; t < topology.triangle_count(); ++t) {
    const Eigen::Vector3d axis = random_rotation(random).col(0);
    if (patch[t]) input.frames[t] = Eigen::AngleAxisd(1.0, axis).toRotationMatrix() * input.frames[t];
  }
  const detail::PositionSolver solver(topology);
  const Points reference = right_only_on(topology, pose, around(topology, patch, 1));
  const std::vector<char> near = around(topology, patch, 0);
  const Eigen::VectorXd full = Eigen::VectorXd::Ones(topology.triangle_count());
  const double plain = far_side_error(topology, solver.solve(input.local, input.frames, reference, full, 0.0), pose, near);
  const double leaning = far_side_error(topology, solver.solve(input.local, input.frames, reference, full, kScale), pose, near);
  EXPECT_GT(plain, 0.01) << "the turned patch strains the rest of a plain least-squares fit";
  EXPECT_LT(leaning, 0.5 * plain);
}

TEST_P(PositionSolverTest, AnUntrustedReferenceGivesThePlainFit) {
  const MeshTopology topology = GetParam().mesh.topology();
  const Points& pose = GetParam().mesh.positions;
  ExactInput input = exact_input(topology, pose);
  std::mt19937 random(11);
  for (auto& frame : input.frames) frame = Eigen::AngleAxisd(0.3, random_rotation(random).col(0)).toRotationMatrix() * frame;
  const detail::PositionSolver solver(topology);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(topology.triangle_count());
  const Points plain = solver.solve(input.local, input.frames, pose, Eigen::VectorXd::Ones(topology.triangle_count()), 0.0);
  EXPECT_EQ(max_vertex_distance(solver.solve(input.local, input.frames, pose, none, kScale), plain), 0.0);
  EXPECT_EQ(max_vertex_distance(solver.solve(input.local, input.frames, Points::Zero(pose.rows(), 3), none, kScale), plain), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Families, PositionSolverTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

}  // namespace
}  // namespace shape_manifold::test
