#include "shape_manifold/control_mesh.h"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <array>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace shape_manifold {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;  // info: the point's index
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, CGAL::Triangulation_data_structure_2<VertexBase>>;
using Triangle = std::array<int, 3>;

// Below this fraction of the squared bounding box diagonal, twice the largest triangle's area means
// the points lie on a line up to rounding: every triangle would be a sliver.
constexpr double kCollinearTolerance = 1e-12;
// Below this side of the bounding box, squared lengths and areas underflow towards subnormal numbers.
constexpr double kSmallestSpread = 1e-100;

void check_points(const Eigen::Ref<const Points2>& points) {
  if (points.rows() < 3) {
    throw std::invalid_argument("a triangulation needs at least 3 points, got " + std::to_string(points.rows()));
  }
  require_computable(points, "points");
  const double spread = (points.colwise().maxCoeff() - points.colwise().minCoeff()).maxCoeff();
  if (spread > 0.0 && spread < kSmallestSpread) {
    std::ostringstream message;
    message << "the points span only " << spread << " (the longer side of their bounding box), a scale too small to compute with "
            << "(below " << kSmallestSpread << "): scale the layout up";
    throw std::invalid_argument(message.str());
  }
}

/// Inserts the points in index order, so that a point equal to an earlier one is caught with that one's index.
Delaunay triangulated(const Eigen::Ref<const Points2>& points) {
  Delaunay delaunay;
  Delaunay::Face_handle hint;  // the last insertion's face: the next point is usually near it
  for (int i = 0; i < static_cast<int>(points.rows()); ++i) {
    const std::size_t count = delaunay.number_of_vertices();
    const Delaunay::Vertex_handle vertex = delaunay.insert(Kernel::Point_2(points(i, 0), points(i, 1)), hint);
    if (delaunay.number_of_vertices() == count) {
      throw std::invalid_argument("points " + std::to_string(vertex->info()) + " and " + std::to_string(i) +
                                  " coincide: a triangulation cannot hold both");
    }
    vertex->info() = i;
    hint = vertex->face();
  }
  return delaunay;
}

/// The counter-clockwise triangles of the finite faces, each rotated to start at its lowest index, sorted.
std::vector<Triangle> canonical_triangles(const Delaunay& delaunay) {
  std::vector<Triangle> triangles;
  for (const Delaunay::Face_handle face : delaunay.finite_face_handles()) {
    Triangle triangle{face->vertex(0)->info(), face->vertex(1)->info(), face->vertex(2)->info()};
    std::rotate(triangle.begin(), std::min_element(triangle.begin(), triangle.end()), triangle.end());
    triangles.push_back(triangle);
  }
  std::sort(triangles.begin(), triangles.end());
  return triangles;
}

/// Throws unless some triangle has an area that rounding cannot explain (none: exactly collinear points).
void require_spread(const Eigen::Ref<const Points2>& points, const std::vector<Triangle>& triangles) {
  double largest = 0.0;
  for (const Triangle& t : triangles) {
    const Eigen::RowVector2d u = points.row(t[1]) - points.row(t[0]), v = points.row(t[2]) - points.row(t[0]);
    largest = std::max(largest, u.x() * v.y() - u.y() * v.x());
  }
  const double extent = (points.colwise().maxCoeff() - points.colwise().minCoeff()).squaredNorm();
  if (largest <= kCollinearTolerance * extent) {
    throw std::invalid_argument("all " + std::to_string(points.rows()) +
                                " points lie on one line (collinear, up to rounding): they span no triangle");
  }
}

}  // namespace

Triangles delaunay_triangulation(const Eigen::Ref<const Points2>& points) {
  check_points(points);
  const std::vector<Triangle> triangles = canonical_triangles(triangulated(points));
  require_spread(points, triangles);
  Triangles result(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int corner = 0; corner < 3; ++corner) result(static_cast<Eigen::Index>(t), corner) = triangles[t][corner];
  }
  return result;
}

}  // namespace shape_manifold
