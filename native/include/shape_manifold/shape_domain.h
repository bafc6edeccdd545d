#pragma once
/// @file shape_domain.h
/// The 2D domain M_d-bar of the shape manifold (paper sections 3 step 3 and 4.3): the limit surface of
/// the interpolated 2D control mesh, whose vertices are the keyframes' layout points phi_j. Since the
/// same weights c(f, u, v) give both the domain point sum_j c_j phi_j and the shape sum_j c_j Q_j, a
/// point the user picks in the plane maps back to weights over keyframes (paper 4.3.2) by inverting
/// the domain map: locate() and weights_at().

#include "shape_manifold/loop_surface.h"
#include "shape_manifold/mesh_topology.h"
#include "shape_manifold/shape_layout.h"

#include <Eigen/Core>

#include <memory>

namespace shape_manifold {

namespace detail {
struct ShapeDomainData;
}  // namespace detail

/// A domain whose least_area_ratio() is below this has nearly folded: it squeezes some tessellation
/// triangle to under a thousandth of its share of its control triangle, and weights change steeply there.
inline constexpr double kNearlyFoldedAreaRatio = 1e-3;

/// The 2D domain of a LoopSurface over the keyframe points, with point location.
///
/// Point location tessellates each control face uniformly, buckets the tessellation triangles in a
/// grid, starts from the barycentric (u, v) inside the tessellation triangle holding the point and
/// finishes with Newton iterations on the exact map (crossing into neighbouring faces when needed).
/// The object is immutable; copies share their data (cheap) and every query is thread-safe.
class ShapeDomain {
 public:
  /// Where a 2D point lies in the domain.
  struct Location {
    int face = 0;        ///< control face
    double u = 0.0;      ///< parameter in the face (u, v >= 0, u + v <= 1)
    double v = 0.0;      ///< parameter in the face
    bool inside = true;  ///< false: the point lies outside the domain and was snapped to its outline
    Eigen::Vector2d point = Eigen::Vector2d::Zero();  ///< the domain point at (face, u, v)
  };

  /// @param surface the Loop surface over the control mesh (copied; copies share their data).
  /// @param keyframe_points n x 2 layout points phi_j of the control vertices.
  /// @param tessellation_rate segments per control edge of the tessellation, in [1, 256].
  /// @throws std::invalid_argument if keyframe_points does not have n rows or holds a non-finite or too
  ///         large value (see require_computable(); the message names the row),
  ///         the rate is out of range, a control triangle has non-positive signed area in the plane
  ///         (degenerate or clockwise), or the boundary of the control mesh is not a single closed loop
  ///         (the domain must be a disk).
  ShapeDomain(const LoopSurface& surface, const Eigen::Ref<const Points2>& keyframe_points, int tessellation_rate = 16);

  /// The Loop surface this domain inverts.
  const LoopSurface& surface() const;
  /// n x 2 keyframe points phi_j.
  const Points2& keyframe_points() const;
  /// Segments per control edge of the tessellation.
  int tessellation_rate() const;

  /// The domain point at (u, v) of control face `face`: weights(face, u, v) . keyframe_points.
  /// @throws std::invalid_argument as LoopSurface::evaluate().
  Eigen::Vector2d point(int face, double u, double v) const;

  /// Inverse of point(): the face and (u, v) whose domain point is `point` (to about 1e-14 of the
  /// domain size, its bounding box diagonal). A point outside the domain (by more than 1e-9 of its
  /// size) snaps to the nearest point of its outline (the limit boundary curve, not the tessellated
  /// polyline), with inside = false. On a shared edge or vertex any one of the faces is returned.
  /// Keyframe j's point phi_j (exact mode) locates at its control vertex. Where the domain map folds
  /// (see folded_triangle_count()) a point has several preimages; the one returned is the preimage
  /// whose parameter the piecewise-linear control mesh places nearest to the point (for phi_j: vertex j).
  /// @throws std::invalid_argument if point is not finite or lies more than 1e6 domain sizes from the
  ///         centre of the domain's bounding box (too far for its nearest outline point to be told apart).
  Location locate(const Eigen::Vector2d& point) const;

  /// n weights over the keyframes (sum 1) at the located point: weights of locate(point).
  /// @throws std::invalid_argument as locate().
  Eigen::VectorXd weights_at(const Eigen::Vector2d& point) const;

  /// The boundary of the domain as m x 2 points of the tessellation, counter-clockwise; the polyline
  /// is closed, its last point joining the first (which is not repeated).
  Points2 outline() const;

  /// #P x 2 points of the tessellation (shared between neighbouring faces), for drawing.
  const Points2& tessellation_points() const;
  /// #T' x 3 triangles of the tessellation (rate^2 per control face, oriented as their control face,
  /// counter-clockwise where the map does not fold), for drawing.
  const Triangles& tessellation_triangles() const;
  /// Tessellation triangles that are clockwise or degenerate: 0 unless the domain map folds over itself,
  /// which the limit of a control mesh with sliver triangles (thin Delaunay triangles along the hull of
  /// a layout) can do. Where it folds, nearby points may locate on different sheets of the fold.
  int folded_triangle_count() const;
  /// Least ratio, over the tessellation triangles, of a triangle's area to its share of its control
  /// triangle's area in the keyframe points (that area times the triangle's fraction of the (u, v)
  /// parameter triangle): 1 where the map is affine, <= 0 where it folds (folded_triangle_count() > 0),
  /// near 0 where it nearly folds, and weights_at() changes fast across that triangle.
  double least_area_ratio() const;

 private:
  std::shared_ptr<const detail::ShapeDomainData> data_;
};

}  // namespace shape_manifold
