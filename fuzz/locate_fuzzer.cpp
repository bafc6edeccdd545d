// Fuzz target of point location in the shape domain: 3 to 8 keyframe points on a coarse grid (so
// that cocircular and nearly collinear layouts are common), their Delaunay control mesh, its Loop
// surface and domain, then points to locate, finite or not. Refusals must be std::invalid_argument
// (or std::runtime_error for a singular limit matrix); every location must lie in its face, be finite
// and, inside the domain, map back onto the point.

#include "fuzz_input.h"
#include "shape_manifold/control_mesh.h"
#include "shape_manifold/loop_surface.h"
#include "shape_manifold/shape_domain.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <stdexcept>

namespace {

using shape_manifold::fuzz::FuzzInput;

void require(bool condition) {
  if (!condition) std::abort();
}

std::unique_ptr<shape_manifold::ShapeDomain> domain(FuzzInput& input) {
  const int n = input.integer(3, 8);
  shape_manifold::Points2 points(n, 2);
  for (int j = 0; j < n; ++j) points.row(j) << input.integer(-8, 8), input.integer(-8, 8);
  points *= input.real(1e-3, 1e3);
  try {
    const shape_manifold::LoopSurface surface(n, shape_manifold::delaunay_triangulation(points));
    return std::make_unique<shape_manifold::ShapeDomain>(surface, points, input.integer(1, 8));
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
  return nullptr;
}

Eigen::Vector2d query(FuzzInput& input, const Eigen::Vector2d& centre, double size) {
  switch (input.integer(0, 3)) {
    case 0: return Eigen::Vector2d(input.raw_double(), input.raw_double());  // anything, NaN and 1e300 included
    case 1: return centre + 4.0 * size * Eigen::Vector2d(input.real(-1, 1), input.real(-1, 1));  // around the domain
    default: return centre + 0.5 * size * Eigen::Vector2d(input.real(-1, 1), input.real(-1, 1));  // mostly inside
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput input(data, size);
  const std::unique_ptr<shape_manifold::ShapeDomain> located = domain(input);
  if (!located) return 0;
  const shape_manifold::Points2& keys = located->keyframe_points();
  const Eigen::Vector2d low = keys.colwise().minCoeff(), high = keys.colwise().maxCoeff();
  const double diagonal = (high - low).norm();
  for (int q = 0; q < 8 && !input.empty(); ++q) {
    const Eigen::Vector2d point = query(input, 0.5 * (low + high), diagonal);
    shape_manifold::ShapeDomain::Location where;
    try {
      where = located->locate(point);
    } catch (const std::invalid_argument&) {
      continue;  // a point that is not finite or too large to compute with
    }
    require(where.face >= 0 && where.face < located->surface().face_count());
    require(where.u >= 0.0 && where.v >= 0.0 && where.u + where.v <= 1.0 + 1e-12);
    require(where.point.allFinite());
    if (where.inside) require((where.point - point).norm() <= 1e-9 * diagonal);
  }
  return 0;
}
