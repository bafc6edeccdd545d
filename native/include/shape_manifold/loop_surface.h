#pragma once
/// @file loop_surface.h
/// The interpolating Loop subdivision surface of the shape space (paper section 4.2), computed as
/// weights over the keyframes. The control mesh has the keyframes as vertices (the Delaunay triangles
/// of their 2D layout, paper section 3 step 2). Everything is linear in the keyframes: a surface point
/// is sum_j c_j Q_j, so the surface is n-vectors c of weights and never touches the 2|E|-dimensional
/// feature vectors Q_j.
///
/// Subdivision follows OpenSubdiv 3.5 (Sdc::SCHEME_LOOP, boundaries as B-spline creases and
/// single-face boundary vertices as corners: VTX_BOUNDARY_EDGE_AND_CORNER), which this header keeps
/// private. Control points are M Q: M = B^-1 interpolates the keyframes exactly, or M is the T-step
/// progressive-interpolation matrix of paper eq (3).

#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <memory>
#include <tuple>

namespace shape_manifold {

/// How the control points are made from the keyframes.
enum class InterpolationMode {
  Exact,        ///< control points B^-1 Q: the limit surface passes through every keyframe
  Progressive,  ///< paper eq (3): T steps of progressive iterative interpolation, leaving (I - B)^(T+1) Q
};

/// Settings of a LoopSurface.
struct LoopSurfaceOptions {
  /// Exact (control points B^-1 Q) or the paper's progressive iteration.
  InterpolationMode interpolation = InterpolationMode::Exact;
  /// Steps T of progressive interpolation (paper eq (3); the paper uses 5), >= 0; 0 gives control points
  /// Q, the approximating surface. Ignored in exact mode.
  int progressive_steps = 5;
};

namespace detail {
struct LoopSurfaceData;
}  // namespace detail

/// Loop subdivision surface over a triangle control mesh whose vertices are the keyframes.
///
/// Face f is parameterised as OpenSubdiv parameterises triangles (Bfr::Parameterization TRI):
/// (u, v) with u, v >= 0, u + v <= 1; corner k of triangles()(f, .) sits at (0, 0), (1, 0), (0, 1)
/// for k = 0, 1, 2, and side k (corner k to corner k + 1) is (t, 0), (1 - t, t), (0, 1 - t), t in [0, 1].
/// Patches whose corners are regular are evaluated exactly (quartic box splines, C2); around an
/// extraordinary vertex OpenSubdiv refines 4 levels and approximates the last 1/16 of the parameter
/// range by Gregory triangles, exact at the vertex itself (so B is exact).
/// The object is immutable; copies share their data (cheap) and evaluation is thread-safe.
class LoopSurface {
 public:
  /// @param vertex_count n >= 3 keyframes, each a vertex of at least one triangle.
  /// @param triangles #T x 3 control triangles (vertex indices in [0, n)), consistently oriented
  ///        (counter-clockwise in the layout), every edge shared by at most two of them.
  /// @throws std::invalid_argument on n < 3, no triangles, an index out of range, a triangle using a
  ///         vertex twice, an edge of three or more triangles, inconsistent orientation, a vertex on
  ///         no triangle, or progressive_steps < 0.
  /// @throws std::runtime_error if the limit matrix B is numerically singular (exact mode), or if
  ///         progressive interpolation would not converge (an eigenvalue lambda of B with |1 - lambda|
  ///         >= 1, i.e. a real one outside (0, 2)).
  LoopSurface(int vertex_count, const Eigen::Ref<const Triangles>& triangles, const LoopSurfaceOptions& options = {});

  /// Number of keyframes n (control vertices).
  int vertex_count() const;
  /// Number of control triangles #T.
  int face_count() const;
  /// #T x 3 control triangles, as given.
  const Triangles& triangles() const;
  /// The options in force.
  const LoopSurfaceOptions& options() const;

  /// Weights over the n keyframes of the limit point at parameter (u, v) of control face `face`;
  /// they sum to 1 (to rounding). Optionally the n weights of d/du and d/dv (each summing to 0).
  /// @param weights, du, dv resized to n (no allocation when already of size n).
  /// @throws std::invalid_argument if face is outside [0, #T) or (u, v) is not finite or outside the
  ///         parameter triangle u >= 0, v >= 0, u + v <= 1 (by more than 1e-12, rounding of computed
  ///         parameters; such values are clamped onto the triangle).
  void evaluate(int face, double u, double v, Eigen::VectorXd& weights, Eigen::VectorXd* du = nullptr,
                Eigen::VectorXd* dv = nullptr) const;

  /// B, n x n: row i is the limit-position mask of control vertex i over the control vertices (rows
  /// sum to 1), as OpenSubdiv evaluates the limit surface at vertex i.
  const Eigen::MatrixXd& limit_matrix() const;
  /// M, n x n: control points = M * keyframes. B^-1 in exact mode, sum_{t=0..T} (I - B)^t after T
  /// progressive steps (paper eq (3)). Rows sum to 1.
  const Eigen::MatrixXd& control_matrix() const;
  /// max over keyframes j and entries of |c(vertex j) - e_j| = max |B M - I|: about 1e-15 in exact mode,
  /// the leftover (I - B)^(T+1) of progressive mode.
  double interpolation_residual() const;
  /// Face, u and v of control vertex `vertex`: a corner of the lowest-numbered face containing it.
  /// @throws std::invalid_argument if vertex is outside [0, n).
  std::tuple<int, double, double> vertex_location(int vertex) const;

 private:
  std::shared_ptr<const detail::LoopSurfaceData> data_;
};

}  // namespace shape_manifold
