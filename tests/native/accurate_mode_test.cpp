// Accurate mode against an independent route to the shell energy's minimum: on blends that no mesh
// realises, the solver must reach its convergence test and end where a plain dense Gauss-Newton
// iteration, run until its steps stop changing the shape, ends.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_reconstruction.h"
#include "shape_manifold/rigid_alignment.h"
#include "shape_manifold/shell_energy.h"
#include "test_support.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace shape_manifold::test {
namespace {

// A second pose that no isometry of the first reaches: stretched along x, bent along y, flattened.
Points stretched_and_bent(const Points& pose) {
  Points out = pose;
  for (Eigen::Index v = 0; v < out.rows(); ++v) {
    out(v, 0) *= 1.4;
    out(v, 1) += 0.3 * std::sin(2.0 * pose(v, 0));
    out(v, 2) *= 0.7;
  }
  return out;
}

// Dense Gauss-Newton on E = |r|^2 with step halving, from `start`, until a step moves no vertex by
// more than 1e-12 of the diagonal: an independent route (dense LDLT, no damping schedule, no
// convergence test on the energy) to the minimum the accurate mode should find. The tiny ridge only
// fixes the rigid motions, on which E does not depend.
Points dense_gauss_newton(const MeshTopology& topology, const ShellEnergy& energy, Points positions) {
  const int n = 3 * topology.vertex_count();
  const double diagonal = bounding_box_diagonal(positions);
  Eigen::VectorXd residuals;
  std::vector<ResidualGradient> gradients;
  for (int iteration = 0; iteration < 500; ++iteration) {
    energy.linearize(positions, residuals, &gradients);
    Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(residuals.size(), n);
    for (std::size_t k = 0; k < gradients.size(); ++k) {
      for (int i = 0; i < gradients[k].count; ++i) {
        jacobian.block<1, 3>(static_cast<Eigen::Index>(k), 3 * gradients[k].vertices[i]) += gradients[k].gradient[i].transpose();
      }
    }
    Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    normal.diagonal() += 1e-12 * normal.diagonal().cwiseMax(1.0);
    const Eigen::VectorXd step = normal.ldlt().solve(-jacobian.transpose() * residuals);
    const double current = residuals.squaredNorm();
    double alpha = 1.0;
    Points candidate;
    for (; alpha > 1e-6; alpha *= 0.5) {
      candidate = positions + alpha * Eigen::Map<const Points>(step.data(), topology.vertex_count(), 3);
      if (energy.value(candidate) < current) break;
    }
    if (!(alpha > 1e-6)) break;  // no lower energy along the step: at the minimum to rounding
    positions = candidate;
    if (alpha * step.cwiseAbs().maxCoeff() <= 1e-12 * diagonal) break;
  }
  return positions;
}

struct AccurateCase {
  std::string name;
  TestMesh mesh;
};

void PrintTo(const AccurateCase& c, std::ostream* out) { *out << c.name; }

std::vector<AccurateCase> accurate_cases() {
  std::vector<AccurateCase> cases;
  for (const MeshFamily& family : mesh_families()) {
    if (family.name == "closed" || family.name == "boundary" || family.name == "two_pieces") {
      cases.push_back({family.name, family.mesh});
    }
  }
  return cases;
}

class AccurateModeTest : public ::testing::TestWithParam<AccurateCase> {};

TEST_P(AccurateModeTest, ThreeFrameBlendsConvergeToTheMinimumADenseGaussNewtonFinds) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const Points a = mesh.positions, b = stretched_and_bent(a);
  const RowMatrix keys = pose_features(topology, stack_poses({a, b}));
  ReconstructionOptions options;
  options.mode = ReconstructionMode::Accurate;
  options.shell_tolerance = 1e-12;  // to rounding, to meet the dense minimum to 1e-6 of the diagonal
  Reconstructor accurate(topology, options), fast(topology);
  for (const double t : {0.25, 0.5, 0.75}) {
    const Eigen::VectorXd features = ((1.0 - t) * keys.row(0) + t * keys.row(1)).transpose();
    const Points reference = (1.0 - t) * a + t * b;
    const ReconstructionResult result = accurate.reconstruct(features, reference, false);
    const ShellEnergy energy(topology, features);
    const Points start = fast.reconstruct(features, reference, false).positions;
    // Pulled towards the fast result as accurate mode is; both energies are the same up to the rigid
    // motion that places the fast result, which the minimum inherits and align_pieces() takes out.
    ShellEnergy objective = energy;
    objective.anchor(start, options.anchor_weight);
    Points minimum = dense_gauss_newton(topology, objective, start);
    align_pieces(topology, minimum, reference, Eigen::VectorXd());  // each piece placed as the reconstruction places it
    const double minimum_energy = energy.value(minimum), diagonal = bounding_box_diagonal(minimum);
    ASSERT_GT(minimum_energy, 1e-8) << "the blend must not be realisable, or there is nothing to find";
    EXPECT_TRUE(result.report.converged) << "t = " << t;
    EXPECT_LT(result.report.shell_iterations, options.max_shell_iterations) << "t = " << t;
    EXPECT_NEAR(result.report.energy, minimum_energy, 1e-8 * minimum_energy) << "t = " << t;
    EXPECT_LE(max_vertex_distance(result.positions, minimum), 1e-6 * diagonal) << "t = " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Families, AccurateModeTest, ::testing::ValuesIn(accurate_cases()), param_name<AccurateCase>);

// Smallest ratio of a triangle's area in `x` to its area in the blend of the two poses' areas; the
// area term of the shell energy is what keeps a blend's triangles from being pressed flat.
double thinnest_area_ratio(const MeshTopology& topology, const Points& x, const Points& a, const Points& b, double t) {
  double thinnest = std::numeric_limits<double>::infinity();
  for (int f = 0; f < topology.triangle_count(); ++f) {
    const double blended = (1.0 - t) * triangle_area(topology, a, f) + t * triangle_area(topology, b, f);
    thinnest = std::min(thinnest, triangle_area(topology, x, f) / blended);
  }
  return thinnest;
}

// A second pose of `a`, stretched, bent and rough: blends with `a` are realised by no mesh, and are
// where lengths alone would let triangles be pressed flat.
Points rough_pose(const MeshTopology& topology, const Points& a, unsigned seed) {
  std::mt19937 random(seed);
  return jittered(stretched_and_bent(a), 0.3 * mean_edge_length(topology, a), random);
}

class AccurateModeFamilyTest : public ::testing::TestWithParam<MeshFamily> {};

TEST_P(AccurateModeFamilyTest, ConvergesOnBlendsNoMeshRealisesWithoutPressingATriangleFlat) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const Points a = mesh.positions, b = rough_pose(topology, a, 41);
  const RowMatrix keys = pose_features(topology, stack_poses({a, b}));
  ReconstructionOptions options;
  options.mode = ReconstructionMode::Accurate;
  Reconstructor accurate(topology, options);
  for (const double t : {0.25, 0.5, 0.75}) {
    const Eigen::VectorXd features = ((1.0 - t) * keys.row(0) + t * keys.row(1)).transpose();
    const ReconstructionResult result = accurate.reconstruct(features, (1.0 - t) * a + t * b, false);
    EXPECT_TRUE(result.report.converged) << "t = " << t;
    EXPECT_GT(thinnest_area_ratio(topology, result.positions, a, b, t), 0.5) << "t = " << t;
  }
}

// The default bending weight is far below the stretching weight, as in a thin shell, so that a blend
// no mesh realises keeps its lengths and areas and gives up on its angles. For minimisers x_mu of
// S + mu B (S: the length and area terms, B: bending), mu < 1 gives S(x_mu) <= S(x_1): the default
// must keep the blend's lengths and areas at least as well as bending as stiff as stretching does.
TEST_P(AccurateModeFamilyTest, DefaultBendingWeightKeepsLengthsAndAreasBetterThanAStiffOne) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const Points a = mesh.positions, b = rough_pose(topology, a, 43);
  const RowMatrix keys = pose_features(topology, stack_poses({a, b}));
  ReconstructionOptions soft, stiff;
  soft.mode = stiff.mode = ReconstructionMode::Accurate;
  stiff.bending_weight = 1.0;
  ASSERT_LT(soft.bending_weight, stiff.bending_weight);
  Reconstructor soft_reconstructor(topology, soft), stiff_reconstructor(topology, stiff);
  for (const double t : {0.25, 0.5, 0.75}) {
    const Eigen::VectorXd features = ((1.0 - t) * keys.row(0) + t * keys.row(1)).transpose();
    const Points reference = (1.0 - t) * a + t * b;
    const ShellEnergy stretching(topology, features, 0.0);  // S: lengths and areas only
    const double soft_stretching = stretching.value(soft_reconstructor.reconstruct(features, reference, false).positions);
    const double stiff_stretching = stretching.value(stiff_reconstructor.reconstruct(features, reference, false).positions);
    ASSERT_GT(stiff_stretching, 1e-8) << "the blend must not be realisable, t = " << t;
    EXPECT_LE(soft_stretching, stiff_stretching) << "t = " << t;
  }
}

// For minimisers of S + rho D (S the shell energy, D the pull's distance to the fast result), a larger
// rho cannot give a larger D, nor a smaller S; and from the fast result, accurate mode only lowers S.
TEST_P(AccurateModeFamilyTest, ThePullKeepsFramesNearerTheirFastResultsThanTheShellEnergyAlone) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const Points a = mesh.positions, b = rough_pose(topology, a, 47);
  const RowMatrix keys = pose_features(topology, stack_poses({a, b}));
  ReconstructionOptions pulled, free;
  pulled.mode = free.mode = ReconstructionMode::Accurate;
  pulled.shell_tolerance = free.shell_tolerance = 1e-12;  // the minima themselves
  free.anchor_weight = 0.0;
  ASSERT_GT(pulled.anchor_weight, 0.0);
  Reconstructor pulled_reconstructor(topology, pulled), free_reconstructor(topology, free), fast(topology);
  for (const double t : {0.25, 0.5, 0.75}) {
    const Eigen::VectorXd features = ((1.0 - t) * keys.row(0) + t * keys.row(1)).transpose();
    const Points reference = (1.0 - t) * a + t * b;
    const ReconstructionResult fast_result = fast.reconstruct(features, reference, false);
    const ReconstructionResult with_pull = pulled_reconstructor.reconstruct(features, reference, false);
    const ReconstructionResult without = free_reconstructor.reconstruct(features, reference, false);
    ShellEnergy distance(topology, features, 0.0, 0.0);  // D alone: the length terms subtracted below
    distance.anchor(fast_result.positions, 1.0);
    const ShellEnergy lengths(topology, features, 0.0, 0.0);
    auto pull_distance = [&](const Points& x) { return distance.value(x) - lengths.value(x); };
    ASSERT_GT(without.report.energy, 1e-8) << "the blend must not be realisable, t = " << t;
    EXPECT_LE(pull_distance(with_pull.positions), pull_distance(without.positions) * (1.0 + 1e-6)) << "t = " << t;
    EXPECT_GE(with_pull.report.energy, without.report.energy * (1.0 - 1e-6)) << "t = " << t;
    EXPECT_LT(with_pull.report.energy, fast_result.report.energy) << "t = " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Families, AccurateModeFamilyTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

}  // namespace
}  // namespace shape_manifold::test
