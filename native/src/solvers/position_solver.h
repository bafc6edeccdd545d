#pragma once
// The position solve of the reconstruction (paper section 4.3.2, after Wang, Liu and Tong 2012): vertex
// positions whose triangle sides best match, in least squares, each triangle's local shape turned by its
// frame (a Poisson solve, its matrix depending only on connectivity and factored once). Internal to the core.
//
// Blended features that no mesh realises give triangles that cannot all be fitted together, and a plain
// least-squares fit spreads their misfit over the whole piece: a blend of two faces whose lips fold
// differently comes out stretched far from the mouth. So the solve is repeated kMisfitRounds times,
// each triangle's target leaning from its own turned shape towards the reference's triangle by how badly
// the triangle fitted in the solve before, as far as the frame solve trusts the reference there:
//
//   target_t = S_t + (1 - w_t) trust_t (X_t - S_t),   w_t = 1 / (1 + (m_t / misfit_scale)^2),
//
// S_t the triangle's sides turned by its frame, X_t the reference's sides, m_t = |sides of t in the last
// solve - S_t| / |S_t| (Frobenius norms over its three sides, |S_t| the triangle's size). Every step is
// continuous in the features, so a sweep moves evenly; a keyframe's triangles (m_t at rounding level)
// keep their own shapes to rounding, and where the reference is not trusted (a vertex blend that shrinks
// a turning limb) the targets hardly move.

#include "core/local_triangles.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>
#include <Eigen/SparseCholesky>

#include <vector>

namespace shape_manifold::detail {

// Solves after the first, each weighing the misfits of the one before.
inline constexpr int kMisfitRounds = 2;

class PositionSolver {
 public:
  // Pins the first vertex of each piece (which removes its translation) and factors the Laplacian.
  // Throws std::runtime_error if the factorisation fails.
  explicit PositionSolver(const MeshTopology& topology);

  // #V x 3 positions for `frames` (#T rotations, local (x, y, 0) -> space) of the local triangles; the
  // reference (#V x 3) in the frames' space and its trust (#T, in [0, 1]) as the frame solve has them;
  // misfit_scale > 0 (ReconstructionOptions::misfit_scale), 0 for the plain fit alone. Vertices on no
  // triangle come out at the origin.
  Points solve(const LocalTriangles& local, const std::vector<Eigen::Matrix3d>& frames,
               const Eigen::Ref<const Points>& reference, const Eigen::VectorXd& trust, double misfit_scale) const;

 private:
  using SideRows = Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>;

  // #T x 9: the three sides (corner k to k + 1, k = 0, 1, 2) of each triangle turned by its frame.
  SideRows turned_sides(const LocalTriangles& local, const std::vector<Eigen::Matrix3d>& frames) const;
  // The same layout for the sides of `positions`.
  SideRows sides_of(const Eigen::Ref<const Points>& positions) const;
  // Positions whose sides best match `targets` (#T x 9) in least squares.
  Points fit(const SideRows& targets) const;

  Triangles triangles_;      // #T x 3, the topology's
  int vertex_count_;
  std::vector<int> reduced_;  // unknown of each vertex, -1 for pinned and loose vertices
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> laplacian_;
  int unknowns_ = 0;
};

}  // namespace shape_manifold::detail
