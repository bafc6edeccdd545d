#include "core/reference_frames.h"
#include "solvers/frame_solver.h"
#include "solvers/shell_solver.h"

#include "core/local_triangles.h"
#include "shape_manifold/mesh_features.h"
#include "shape_manifold/shell_energy.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>

#include <string>
#include <utility>
#include <vector>

namespace shape_manifold::test {
namespace {

// Meshes whose frame and shell systems differ in shape: closed, open, two pieces, a non-manifold edge.
std::vector<std::pair<std::string, TestMesh>> meshes() {
  return {{"icosphere", icosphere(2)}, {"open grid", open_grid(6, 5)}, {"two pieces", two_pieces()},
          {"non-manifold fin", non_manifold_fin()}};
}

// The features halfway between a mesh and its wobbled pose: a blend, so the frame weights are not all 1.
Eigen::VectorXd blend_features(const MeshTopology& topology, const Points& positions) {
  return 0.5 * (mesh_features(topology, positions) + mesh_features(topology, wobbled(positions)));
}

// A system handed out as a sparse matrix, solved by Eigen's simplicial LDL^T, against the own
// supernodal factorisation of the same blocks: two routes, one solution, and A symmetric.
void expect_same_solution(detail::BlockCholesky& own, const detail::BlockCholesky::Rhs& rhs, const std::string& name) {
  const Eigen::SparseMatrix<double> a = own.matrix();
  ASSERT_EQ(a.rows(), rhs.rows()) << name;
  EXPECT_EQ((a - Eigen::SparseMatrix<double>(a.transpose())).norm(), 0.0) << name;
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(a);
  ASSERT_EQ(ldlt.info(), Eigen::Success) << name;
  const Eigen::MatrixXd expected = ldlt.solve(Eigen::MatrixXd(rhs));
  ASSERT_TRUE(own.factorize(1)) << name;
  EXPECT_LT((own.solve(rhs) - expected).norm(), 1e-9 * expected.norm()) << name;
}

TEST(SolverSystems, FrameSystemSolvesLikeEigensFactorisation) {
  for (const auto& [name, mesh] : meshes()) {
    const MeshTopology topology = mesh.topology();
    const Eigen::VectorXd features = blend_features(topology, mesh.positions);
    const int E = topology.edge_count();
    const detail::FrameSolver solver(topology);
    const detail::LocalTriangles local = detail::build_local_triangles(topology, features.tail(E), 1e-4);
    detail::FrameWorkspace workspace;
    const detail::ReferenceFrames placed =
        detail::reference_frames(topology, local, mesh.positions, features.tail(E), Eigen::VectorXd());
    const detail::BlockCholesky::Rhs rhs =
        solver.connection_system(local, features.head(E), placed.maps, placed.trust, workspace);
    expect_same_solution(*workspace.connection, rhs, name);
  }
}

TEST(SolverSystems, ShellSystemSolvesLikeEigensFactorisation) {
  for (const auto& [name, mesh] : meshes()) {
    const MeshTopology topology = mesh.topology();
    const ShellEnergy energy(topology, blend_features(topology, mesh.positions));
    detail::ShellSolver solver(topology);
    for (double damping : {1e-6, 1.0}) {
      const detail::BlockCholesky::Rhs rhs = solver.normal_system(energy, wobbled(mesh.positions), damping);
      EXPECT_EQ(rhs.rightCols<2>().norm(), 0.0) << name;
      expect_same_solution(solver.normal(), rhs, name);
    }
  }
}

// Where every edge is stretched and no angle or area term contributes (a pose scaled up, its own
// angles as the target, no area weight), the shell solver's matrix is the whole of half the energy's
// Hessian: J^T J plus the curvature of every length residual. Against central differences of its
// gradient J^T r.
TEST(SolverSystems, ShellSystemIsTheEnergysHessianWhereEveryEdgeIsStretched) {
  for (const auto& [name, mesh] : meshes()) {
    const MeshTopology topology = mesh.topology();
    const ShellEnergy energy(topology, mesh_features(topology, mesh.positions), 1.0, 0.0);
    detail::ShellSolver solver(topology);
    const Points stretched = 1.1 * mesh.positions;
    solver.normal_system(energy, stretched, 0.0);
    const Eigen::MatrixXd model(solver.normal().matrix());
    const double h = 1e-6 * bounding_box_diagonal(mesh.positions);
    Eigen::MatrixXd hessian(model.rows(), model.cols());
    for (Eigen::Index j = 0; j < hessian.cols(); ++j) {
      Points plus = stretched, minus = stretched;
      plus(j / 3, j % 3) += h;
      minus(j / 3, j % 3) -= h;
      // normal_system's right-hand side is -J^T r, the energy's gradient over -2.
      hessian.col(j) =
          (solver.normal_system(energy, minus, 0.0).col(0) - solver.normal_system(energy, plus, 0.0).col(0)) / (2.0 * h);
    }
    EXPECT_LT((model - hessian).cwiseAbs().maxCoeff(), 1e-6 * model.cwiseAbs().maxCoeff()) << name;
  }
}

}  // namespace
}  // namespace shape_manifold::test
