#pragma once
// The frame solve of the reconstruction (after Wang, Liu and Tong 2012): one rotation per triangle,
// mapping its planar local shape into space, such that neighbours across every interior edge differ by
// the rotation that the edge's dihedral angle prescribes. Internal to the core.

#include "solvers/block_cholesky.h"
#include "core/local_triangles.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>
#include <Eigen/SparseCholesky>

#include <array>
#include <memory>
#include <vector>

namespace shape_manifold::detail {

// R_f for every triangle: local coordinates (x, y, 0) -> space.
using Frames = std::vector<Eigen::Matrix3d>;

// Nearest rotation to a 3 x 3 matrix (polar decomposition; SVD where Newton's iteration cannot start).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m);

// Per-caller state of the frame solve: the numeric factorisation (its pattern analysed once).
struct FrameWorkspace {
  std::unique_ptr<BlockCholesky> connection;  // this frame's weighted connection Laplacian and factor
};

class FrameSolver {
 public:
  // Everything that depends on connectivity only: the dual graph of interior edges, one anchor
  // triangle per dual component (a centre of the component), the block pattern of the connection
  // Laplacian, and the closed edge rings around the vertices.
  explicit FrameSolver(const MeshTopology& topology);

  // Frames that best satisfy R_g = R_f T_fg over the interior edges, each anchor's frame fixed to the
  // identity, weighted by w_e, which falls where the transitions around an end vertex of the edge do
  // not close up (blended features that no mesh realises), so that such spots do not bend the rest;
  // and, triangle by triangle, R_f = Q P_f towards the reference's map P_f (reference_frames.h) with a
  // weight that rises where w falls (times the map's trust), Q the best turn of the reference into the
  // anchor's space, one per dual component. The relaxed linear least squares over 3 x 3 matrices (one
  // sparse factorisation, its pattern analysed once, factored on `threads` threads: 1 or 2), each
  // solved block then taken to its rotation, continuously (a collapsing block fades instead of
  // flipping). Exact when the features are integrable and the reference is a rigid motion of that mesh
  // per component (or not trusted).
  void solve(const LocalTriangles& local, const Eigen::Ref<const Eigen::VectorXd>& angles, const Frames& reference,
             const Eigen::VectorXd& trust, Frames& frames, FrameWorkspace& workspace, int threads) const;
  // The linear system that solve() factors and solves for these features and reference maps: the
  // weighted connection Laplacian with the prior over the non-anchor triangles, assembled into
  // workspace.connection (not factored), and the anchors' right-hand side (3 columns), so that tests and
  // benchmarks can give other solvers the same system.
  BlockCholesky::Rhs connection_system(const LocalTriangles& local, const Eigen::Ref<const Eigen::VectorXd>& angles,
                                       const Frames& reference, const Eigen::VectorXd& trust,
                                       FrameWorkspace& workspace) const;

  // Dual component of each triangle; triangles joined by interior edges share one.
  const std::vector<int>& triangle_component() const { return component_; }
  int component_count() const { return static_cast<int>(anchors_.size()); }

 private:
  // What solve() assembles: the matrix (into the workspace), the anchors' right-hand side and the prior's
  // (pinned, to be turned after the solve), and the transitions and weights the turn needs.
  struct System {
    std::vector<Eigen::Matrix3d> transition;
    Eigen::VectorXd weights, prior;  // per interior edge, per triangle
    BlockCholesky::Rhs rhs, pinned;
  };
  System build_system(const LocalTriangles& local, const Eigen::Ref<const Eigen::VectorXd>& angles, const Frames& reference,
                      const Eigen::VectorXd& trust, FrameWorkspace& workspace) const;
  void build_connection_pattern();
  BlockCholesky::Rhs assemble(const std::vector<Eigen::Matrix3d>& transition, const Eigen::VectorXd& weights,
                              const Frames& reference, const Eigen::VectorXd& prior, BlockCholesky& matrix,
                              BlockCholesky::Rhs& pinned) const;
  Eigen::VectorXd ring_holonomy(const std::vector<Eigen::Matrix3d>& transition) const;  // radians, per ring
  void build_vertex_rings(const MeshTopology& topology);
  void transitions(const LocalTriangles& local, const Eigen::Ref<const Eigen::VectorXd>& angles,
                   std::vector<Eigen::Matrix3d>& out) const;
  Eigen::VectorXd consistency_weights(const Eigen::VectorXd& holonomy) const;  // per interior edge
  Eigen::VectorXd prior_weights(const Eigen::VectorXd& holonomy, const Eigen::VectorXd& trust) const;  // per triangle

  std::vector<int> edges_;            // interior edges
  std::vector<int> first_, second_;   // their triangles (forwards, backwards)
  std::vector<int> first_side_, second_side_;
  std::vector<int> anchors_;
  std::vector<int> component_;
  std::vector<int> reduced_;          // row of a triangle in the reduced Laplacian, -1 for anchors
  int unknowns_ = 0;                  // non-anchor triangles
  std::shared_ptr<const BlockPattern> connection_;  // analysed pattern of the connection Laplacian
  std::vector<std::pair<int, bool>> edge_slot_;      // per interior edge: its block (b, a), stored transposed?
  // Closed rings of interior edges around interior vertices (CSR over vertices with a closed ring):
  // signed steps 2 i + (0 if crossing first -> second, 1 if backwards).
  std::vector<int> ring_offsets_, ring_steps_, ring_vertex_;
  std::vector<std::array<int, 2>> edge_rings_;  // per interior edge: ring index of each end vertex or -1
  std::vector<std::array<int, 3>> triangle_rings_;  // per triangle: ring index of each corner or -1
};

}  // namespace shape_manifold::detail
