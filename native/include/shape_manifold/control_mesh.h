#pragma once
/// @file control_mesh.h
/// Connectivity of the control mesh (paper section 3, step 2): the Delaunay triangulation of the
/// keyframes' 2D layout, whose triangles then join the keyframes' feature vectors in shape space.

#include "shape_manifold/mesh_topology.h"
#include "shape_manifold/shape_layout.h"

#include <Eigen/Core>

namespace shape_manifold {

/// Delaunay triangulation of n points in the plane (CGAL, exact predicates): #T x 3 point indices, each
/// triangle counter-clockwise, starting at its lowest index, rows in increasing lexicographic order. Its
/// triangles cover the convex hull: #T = 2n - 2 - h for h points on the hull. Where four or more points
/// lie on one circle the Delaunay triangulation is not unique; CGAL's symbolic perturbation picks one
/// (the same for the same input).
/// @throws std::invalid_argument for fewer than 3 points, a NaN or infinite coordinate or one beyond
///         1e30 (see require_computable()), points spanning less than 1e-100 (a scale too small to
///         compute with; the message says so), two points with
///         exactly equal coordinates (the message names both), or all points on one line, exactly or up
///         to rounding (twice the largest triangle's area at most 1e-12 of the squared diagonal of the
///         bounding box: every triangle would be a sliver).
Triangles delaunay_triangulation(const Eigen::Ref<const Points2>& points);

}  // namespace shape_manifold
