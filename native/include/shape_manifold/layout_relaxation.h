#pragma once
/// @file layout_relaxation.h
/// Spreading the keyframe points of a computed layout over their control mesh, so that the domain map
/// does not fold (a departure from the paper, which draws the raw layout; see relax_layout()).
///
/// Why: LLE layouts of real pose sets bunch keyframes together and line them up along the hull (lion,
/// cat, horse and face all do), so their Delaunay triangles include slivers with angles down to 0-4
/// degrees. The interpolating 2D limit surface over such a control mesh (the domain, paper section 3
/// step 3) folds over itself: 8 to 20 % of its area on those sets, where one click has several
/// preimages and the weights jump. The layout's meaning lies in who neighbours whom, the Delaunay
/// connectivity, which relaxation keeps; only the drawing of the control mesh changes.

#include "shape_manifold/mesh_topology.h"
#include "shape_manifold/shape_layout.h"

#include <Eigen/Core>

namespace shape_manifold {

/// Settings of relax_layout().
struct LayoutRelaxationOptions {
  /// Gradient steps at most; the relaxation stops earlier once the energy settles.
  int max_iterations = 20000;
  /// Stop when a step lowers the energy by less than this fraction of it.
  double tolerance = 1e-12;
};

/// New positions for the n points of a triangulated disk, with the same triangles, as close to
/// equilateral as the connectivity allows, oriented and scaled like the input.
///
/// The positions minimise the symmetric Dirichlet energy sum_t (|J_t|^2 + |J_t^-1|^2) of the maps J_t
/// from a unit equilateral triangle onto each triangle t, with a free boundary (the energy is infinite
/// for a degenerate or flipped triangle, so every triangle stays counter-clockwise). The start is the
/// Tutte embedding (boundary on a circle, interior points at the mean of their neighbours), which is
/// valid for any disk; gradient steps with backtracking follow. Last, a similarity (rotation, uniform
/// scale, translation; no reflection) fits the result to `points` in least squares, so the picture
/// keeps the input's orientation and size. Triangles that `points` draw clockwise (by their total
/// signed area) are relaxed as the mirror image, so the result keeps the input's winding either way. The result depends only on the connectivity and on that
/// final fit: the same input gives the same output.
/// @param points n x 2 positions (the layout), used for the final fit only.
/// @param triangles #T x 3 triangles over the n points, all wound alike (e.g. delaunay_triangulation()'s,
///        counter-clockwise), forming a disk: each edge in at most two triangles, one boundary loop, every point on a triangle.
/// @throws std::invalid_argument if points holds a non-finite value, sizes or indices do not match, or
///         the triangles do not form a disk; std::runtime_error if no step lowers the energy from the
///         start (cannot happen for a valid disk: the start has finite energy).
Points2 relax_layout(const Eigen::Ref<const Points2>& points, const Eigen::Ref<const Triangles>& triangles,
                     const LayoutRelaxationOptions& options = {});

}  // namespace shape_manifold
