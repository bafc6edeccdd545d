#include "shape_manifold/shell_energy.h"

#include "shape_manifold/mesh_features.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace shape_manifold::test {
namespace {

using DenseJacobian = Eigen::MatrixXd;  // residuals x 3#V, column 3v + c for coordinate c of vertex v

// E(x) of shell_energy.h written out term by term, with the target areas taken from the target pose.
double energy_by_formula(const MeshTopology& topology, const Points& x, const Points& target, double mu, double kappa) {
  const int E = topology.edge_count();
  const Eigen::VectorXd now = mesh_features(topology, x), goal = mesh_features(topology, target);
  double energy = 0.0;
  for (int e = 0; e < E; ++e) energy += std::pow((now[E + e] - goal[E + e]) / goal[E + e], 2);
  for (int e : topology.interior_edges()) {
    const double area = (triangle_area(topology, target, topology.edge_triangles()(e, 0)) +
                         triangle_area(topology, target, topology.edge_triangles()(e, 1))) / 3.0;
    const double turn = std::remainder(now[e] - goal[e], 2.0 * M_PI);
    energy += mu * goal[E + e] * goal[E + e] / area * turn * turn;
  }
  for (int t = 0; t < topology.triangle_count(); ++t) {
    const double area = triangle_area(topology, target, t);
    energy += kappa * std::pow((triangle_area(topology, x, t) - area) / area, 2);
  }
  return energy;
}

DenseJacobian analytic_jacobian(const ShellEnergy& energy, const Points& x) {
  Eigen::VectorXd residuals;
  std::vector<ResidualGradient> gradients;
  energy.linearize(x, residuals, &gradients);
  DenseJacobian jacobian = DenseJacobian::Zero(residuals.size(), x.size());
  for (Eigen::Index k = 0; k < residuals.size(); ++k) {
    for (int i = 0; i < gradients[k].count; ++i) {
      jacobian.block<1, 3>(k, 3 * gradients[k].vertices[i]) += gradients[k].gradient[i].transpose();
    }
  }
  return jacobian;
}

// Central differences of every residual in every coordinate: also catches a residual that depends on
// a vertex its gradient does not list.
DenseJacobian finite_difference_jacobian(const ShellEnergy& energy, const Points& x, double step) {
  DenseJacobian jacobian(energy.residual_count(), x.size());
  Eigen::VectorXd plus, minus;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Points shifted = x;
    shifted.data()[i] = x.data()[i] + step;
    energy.linearize(shifted, plus, nullptr);
    shifted.data()[i] = x.data()[i] - step;
    energy.linearize(shifted, minus, nullptr);
    jacobian.col(i) = (plus - minus) / (2.0 * step);
  }
  return jacobian;
}

// Largest error of a block of Jacobian rows relative to the largest entry of each row.
double worst_relative_row_error(const DenseJacobian& analytic, const DenseJacobian& numeric, Eigen::Index first,
                                Eigen::Index count) {
  double worst = 0.0;
  for (Eigen::Index k = first; k < first + count; ++k) {
    const double scale = std::max(analytic.row(k).cwiseAbs().maxCoeff(), numeric.row(k).cwiseAbs().maxCoeff());
    if (scale > 0.0) worst = std::max(worst, (analytic.row(k) - numeric.row(k)).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

class ShellEnergyFamilyTest : public ::testing::TestWithParam<MeshFamily> {};

TEST_P(ShellEnergyFamilyTest, VanishesAtThePosesOwnFeatures) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const Eigen::VectorXd features = mesh_features(topology, mesh.positions);
  for (double mu : {0.0, 1.0, 10.0}) {
    for (double kappa : {0.0, 30.0}) {
      const ShellEnergy energy(topology, features, mu, kappa);
      EXPECT_EQ(energy.residual_count(), topology.edge_count() + static_cast<int>(topology.interior_edges().size()) +
                                             topology.triangle_count());
      EXPECT_LT(energy.value(mesh.positions), 1e-24) << "mu " << mu << ", kappa " << kappa;
      EXPECT_LT(energy.max_relative_length_error(mesh.positions), 1e-14);
      EXPECT_NEAR(shell_energy(topology, mesh.positions, features, mu, kappa), energy.value(mesh.positions), 1e-24);
    }
  }
}

TEST_P(ShellEnergyFamilyTest, ValueAndLengthErrorsMatchTheDocumentedFormula) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(29);
  const double amount = 0.1 * mean_edge_length(topology, mesh.positions);
  const Points target = jittered(mesh.positions, amount, random), x = jittered(mesh.positions, amount, random);
  const Eigen::VectorXd goal = mesh_features(topology, target);
  const int E = topology.edge_count();
  const Eigen::ArrayXd relative =
      ((mesh_features(topology, x).tail(E) - goal.tail(E)).array() / goal.tail(E).array()).abs();
  for (double mu : {0.0, 0.5, 3.0}) {
    for (double kappa : {0.0, 2.0, ShellEnergy::kDefaultAreaWeight}) {
      const ShellEnergy energy(topology, goal, mu, kappa);
      const double expected = energy_by_formula(topology, x, target, mu, kappa);
      EXPECT_NEAR(energy.value(x), expected, 1e-10 * expected) << "mu " << mu << ", kappa " << kappa;
    }
  }
  const ShellEnergy energy(topology, goal);
  EXPECT_NEAR(energy.max_relative_length_error(x), relative.maxCoeff(), 1e-14);
  EXPECT_NEAR(energy.mean_relative_length_error(x), relative.mean(), 1e-14);
}

TEST_P(ShellEnergyFamilyTest, IsScaleFree) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(31);
  const Points x = jittered(mesh.positions, 0.1 * mean_edge_length(topology, mesh.positions), random);
  Eigen::VectorXd features = mesh_features(topology, mesh.positions);
  const double reference = shell_energy(topology, x, features);
  const double scale = 3.5;
  features.tail(topology.edge_count()) *= scale;
  EXPECT_NEAR(shell_energy(topology, scale * x, features), reference, 1e-11 * reference);
}

TEST_P(ShellEnergyFamilyTest, GradientsMatchCentralDifferencesOfTheResiduals) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(37);
  const double unit = mean_edge_length(topology, mesh.positions);
  const Points x = jittered(mesh.positions, 0.15 * unit, random);
  const ShellEnergy energy(topology, mesh_features(topology, jittered(mesh.positions, 0.1 * unit, random)), 1.5);
  const DenseJacobian analytic = analytic_jacobian(energy, x);
  const DenseJacobian numeric = finite_difference_jacobian(energy, x, 1e-6 * unit);
  const int E = topology.edge_count(), T = topology.triangle_count();
  EXPECT_LT(worst_relative_row_error(analytic, numeric, 0, E), 1e-5) << "length residuals";
  EXPECT_LT(worst_relative_row_error(analytic, numeric, E, energy.residual_count() - E - T), 1e-5)
      << "bending residuals (dihedral-angle gradient)";
  EXPECT_LT(worst_relative_row_error(analytic, numeric, energy.residual_count() - T, T), 1e-5)
      << "area residuals";
}

TEST_P(ShellEnergyFamilyTest, AnchorAddsThePullTermByTermWithItsGradients) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(41);
  const double unit = mean_edge_length(topology, mesh.positions);
  const Points x = jittered(mesh.positions, 0.15 * unit, random), anchor = jittered(mesh.positions, 0.2 * unit, random);
  const Eigen::VectorXd goal = mesh_features(topology, jittered(mesh.positions, 0.1 * unit, random));
  const ShellEnergy shell(topology, goal);
  const int V = topology.vertex_count(), E = topology.edge_count();
  // rho sum_v |x_v - a_v|^2 / h_v^2, h_v the mean target length of v's edges, written out.
  Eigen::VectorXd length_sum = Eigen::VectorXd::Zero(V), edges_at = Eigen::VectorXd::Zero(V);
  for (int e = 0; e < E; ++e) {
    for (int side = 0; side < 2; ++side) {
      length_sum[topology.edges()(e, side)] += goal[E + e];
      edges_at[topology.edges()(e, side)] += 1.0;
    }
  }
  double pull = 0.0;
  for (int v = 0; v < V; ++v) {
    if (edges_at[v] > 0.0) pull += (x.row(v) - anchor.row(v)).squaredNorm() * std::pow(edges_at[v] / length_sum[v], 2);
  }
  for (double rho : {1e-3, 0.5}) {
    ShellEnergy anchored = shell;
    anchored.anchor(anchor, rho);
    EXPECT_EQ(anchored.residual_count(), shell.residual_count() + 3 * V);
    EXPECT_NEAR(anchored.value(x), shell.value(x) + rho * pull, 1e-10 * (shell.value(x) + rho * pull)) << "rho " << rho;
    EXPECT_EQ(anchored.max_relative_length_error(x), shell.max_relative_length_error(x));
    const DenseJacobian analytic = analytic_jacobian(anchored, x);
    const DenseJacobian numeric = finite_difference_jacobian(anchored, x, 1e-6 * unit);
    EXPECT_LT(worst_relative_row_error(analytic, numeric, shell.residual_count(), 3 * V), 1e-6) << "anchor residuals";
    anchored.anchor(anchor, 0.0);
    EXPECT_EQ(anchored.residual_count(), shell.residual_count());
    EXPECT_EQ(anchored.value(x), shell.value(x)) << "rho 0 takes the pull out";
  }
  ShellEnergy anchored = shell;
  EXPECT_THROW(anchored.anchor(anchor.topRows(V - 1), 1.0), std::invalid_argument);
  EXPECT_THROW(anchored.anchor(anchor, -1.0), std::invalid_argument);
  EXPECT_THROW(anchored.anchor(anchor, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  Points broken = anchor;
  broken(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(anchored.anchor(broken, 1.0), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Families, ShellEnergyFamilyTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

TEST(ShellEnergy, RejectsBadFeaturesWeightsAndPositions) {
  const TestMesh mesh = icosphere(1);
  const MeshTopology topology = mesh.topology();
  const Eigen::VectorXd features = mesh_features(topology, mesh.positions);
  Eigen::VectorXd with_nan = features, with_inf = features;
  with_nan[4] = std::numeric_limits<double>::quiet_NaN();
  with_inf[topology.edge_count() + 2] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ShellEnergy(topology, features.head(features.size() - 1)), std::invalid_argument);
  EXPECT_THROW(ShellEnergy(topology, with_nan), std::invalid_argument);
  EXPECT_THROW(ShellEnergy(topology, with_inf), std::invalid_argument);
  EXPECT_THROW(ShellEnergy(topology, features, -1.0), std::invalid_argument);
  EXPECT_THROW(ShellEnergy(topology, features, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(ShellEnergy(topology, features, 1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(ShellEnergy(topology, features, 1.0, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(shell_energy(topology, mesh.positions.topRows(7), features), std::invalid_argument);
}

}  // namespace
}  // namespace shape_manifold::test
