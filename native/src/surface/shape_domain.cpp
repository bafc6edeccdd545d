/// @file shape_domain.cpp
/// The 2D domain of the shape manifold (paper 4.3): tessellation, outline and point location by
/// grid lookup plus Newton iterations on the exact limit map.

#include "shape_manifold/shape_domain.h"

#include "shape_manifold/mesh_features.h"

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace shape_manifold {

namespace {

/// A side of a control face: side k joins corners k and (k + 1) % 3.
struct FaceSide {
  int face = -1;
  int side = -1;
};

/// A tessellation triangle and the parameters of its corners in its control face.
struct PatchTriangle {
  int face = 0;
  std::array<Eigen::Vector2d, 3> uv;
};

/// Uniform grid of square cells, each listing the tessellation triangles whose bounding box meets it.
struct TriangleGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double cell_size = 1.0;
  int columns = 1;
  int rows = 1;
  std::vector<int> cell_start;      // CSR offsets, columns * rows + 1
  std::vector<int> cell_triangles;  // triangle indices of each cell
};

}  // namespace

namespace detail {

struct ShapeDomainData {
  explicit ShapeDomainData(const LoopSurface& loop_surface) : surface(loop_surface) {}

  LoopSurface surface;
  Points2 keyframe_points;
  int rate = 0;
  double scale = 1.0;                               // diagonal of the domain's bounding box, for tolerances
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // of the domain's bounding box
  std::vector<std::array<FaceSide, 3>> neighbours;  // across each side of each face; face -1 on the boundary
  std::vector<FaceSide> boundary;                   // boundary sides in counter-clockwise order
  Points2 tessellation_points;
  Triangles tessellation_triangles;
  std::vector<PatchTriangle> patch_triangles;  // one per tessellation triangle
  TriangleGrid grid;
  int folded_triangle_count = 0;
  double least_area_ratio = 1.0;
  // rate points per boundary side: point s lies on boundary side s / rate at t = (s % rate) / rate
  Points2 outline;
};

}  // namespace detail

namespace {

using Data = detail::ShapeDomainData;

/// Newton stops when the point is matched to this fraction of the domain size (near rounding).
constexpr double kConvergedResidual = 1e-14;
/// ... or when a parameter step is this small.
constexpr double kConvergedStep = 1e-15;
/// A point matched to this fraction of the domain size lies inside the domain.
constexpr double kInsideResidual = 1e-9;
/// Barycentric slack for a point on a tessellation triangle's edge.
constexpr double kBarycentricSlack = 1e-9;
constexpr int kMaxNewtonIterations = 40;
constexpr int kMaxFaceCrossings = 32;
constexpr int kMaxBoundaryIterations = 100;
constexpr int kMaxBracketWidening = 4;
/// Farthest a point to locate may lie from the domain's centre, in domain sizes: beyond it the squared
/// distances that pick the nearest outline point can no longer tell the outline's points apart.
constexpr double kFarthestLocate = 1e6;

/// Parameter (u, v) at position t along side `side` (Bfr::Parameterization TRI, counter-clockwise).
Eigen::Vector2d side_coordinate(int side, double t) {
  switch (side) {
    case 0: return {t, 0.0};
    case 1: return {1.0 - t, t};
    default: return {0.0, 1.0 - t};
  }
}

/// d(u, v)/dt along side `side`.
Eigen::Vector2d side_direction(int side) {
  switch (side) {
    case 0: return {1.0, 0.0};
    case 1: return {-1.0, 1.0};
    default: return {0.0, -1.0};
  }
}

/// Position t along side `side` of a parameter on (or next to) it.
double side_parameter(int side, const Eigen::Vector2d& uv) {
  switch (side) {
    case 0: return std::clamp(uv.x(), 0.0, 1.0);
    case 1: return std::clamp(uv.y(), 0.0, 1.0);
    default: return std::clamp(1.0 - uv.y(), 0.0, 1.0);
  }
}

/// Buffers of one query, so that Newton iterations allocate nothing.
struct Scratch {
  Eigen::VectorXd weights, along_u, along_v;
};

/// The domain point and its derivatives at (u, v) of a face.
struct MapSample {
  Eigen::Vector2d point, along_u, along_v;
};

MapSample sample_map(const Data& data, int face, const Eigen::Vector2d& uv, Scratch& scratch) {
  data.surface.evaluate(face, uv.x(), uv.y(), scratch.weights, &scratch.along_u, &scratch.along_v);
  const auto points = data.keyframe_points.transpose();  // domain point = weights . phi (section 3, step 3)
  return {points * scratch.weights, points * scratch.along_u, points * scratch.along_v};
}

void check_keyframe_points(const LoopSurface& surface, const Eigen::Ref<const Points2>& points, int rate) {
  if (points.rows() != surface.vertex_count()) {
    throw std::invalid_argument("keyframe_points must have " + std::to_string(surface.vertex_count()) +
                                " rows (one per control vertex), got " + std::to_string(points.rows()));
  }
  if (!points.allFinite()) throw std::invalid_argument("keyframe_points holds a NaN or infinite coordinate");
  require_computable(points, "keyframe_points");
  if (rate < 1 || rate > 256) {
    throw std::invalid_argument("tessellation_rate must lie in [1, 256], got " + std::to_string(rate));
  }
}

/// The inverse map is only meaningful for an unfolded control mesh, oriented as the outline.
void check_orientation(const Triangles& triangles, const Points2& points) {
  for (Eigen::Index face = 0; face < triangles.rows(); ++face) {
    const Eigen::Vector2d a = points.row(triangles(face, 0)), b = points.row(triangles(face, 1)),
                          c = points.row(triangles(face, 2));
    const double doubled_area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (!(doubled_area > 0.0)) {
      throw std::invalid_argument("control triangle " + std::to_string(face) +
                                  " is degenerate or clockwise in the keyframe points (signed area " +
                                  std::to_string(0.5 * doubled_area) + ")");
    }
  }
}

std::vector<std::array<FaceSide, 3>> side_neighbours(const Triangles& triangles) {
  std::map<std::pair<int, int>, FaceSide> directed_sides;
  for (int face = 0; face < triangles.rows(); ++face) {
    for (int side = 0; side < 3; ++side) {
      directed_sides[{triangles(face, side), triangles(face, (side + 1) % 3)}] = {face, side};
    }
  }
  std::vector<std::array<FaceSide, 3>> neighbours(static_cast<std::size_t>(triangles.rows()));
  for (int face = 0; face < triangles.rows(); ++face) {
    for (int side = 0; side < 3; ++side) {
      const auto twin = directed_sides.find({triangles(face, (side + 1) % 3), triangles(face, side)});
      if (twin != directed_sides.end()) neighbours[face][side] = twin->second;
    }
  }
  return neighbours;
}

/// Boundary sides chained head to tail from the one leaving the lowest vertex. The faces are
/// counter-clockwise in the plane, so their boundary sides run counter-clockwise around the domain.
std::vector<FaceSide> boundary_loop(const Triangles& triangles,
                                    const std::vector<std::array<FaceSide, 3>>& neighbours) {
  std::map<int, FaceSide> side_from_vertex;
  int side_count = 0;
  for (int face = 0; face < triangles.rows(); ++face) {
    for (int side = 0; side < 3; ++side) {
      if (neighbours[face][side].face >= 0) continue;
      ++side_count;
      if (!side_from_vertex.emplace(triangles(face, side), FaceSide{face, side}).second) {
        throw std::invalid_argument("the control mesh boundary passes twice through vertex " +
                                    std::to_string(triangles(face, side)) + ": the domain must be a disk");
      }
    }
  }
  if (side_count == 0) throw std::invalid_argument("the control mesh has no boundary: the domain must be a disk");
  std::vector<FaceSide> loop{side_from_vertex.begin()->second};
  while (true) {
    const FaceSide last = loop.back();
    const int end_vertex = triangles(last.face, (last.side + 1) % 3);
    const FaceSide next = side_from_vertex.at(end_vertex);  // every boundary vertex starts one side
    if (next.face == loop.front().face && next.side == loop.front().side) break;
    loop.push_back(next);
  }
  if (static_cast<int>(loop.size()) != side_count) {
    throw std::invalid_argument("the control mesh boundary has more than one loop: the domain must be a disk");
  }
  return loop;
}

/// Merges the tessellation points that neighbouring faces share (control vertices and side points),
/// so that the drawn tessellation is one connected mesh.
class TessellationBuilder {
 public:
  explicit TessellationBuilder(const Data& data) : data_(data), rate_(data.rate) {}

  void add_face(int face) {
    std::vector<int> index((rate_ + 1) * (rate_ + 1), -1);  // grid (i, j) -> point, i + j <= rate
    auto at = [&](int i, int j) -> int& { return index[i * (rate_ + 1) + j]; };
    for (int i = 0; i <= rate_; ++i) {
      for (int j = 0; i + j <= rate_; ++j) at(i, j) = point_index(face, i, j);
    }
    for (int i = 0; i < rate_; ++i) {
      for (int j = 0; i + j < rate_; ++j) {
        add_triangle(face, {at(i, j), at(i + 1, j), at(i, j + 1)}, {i, j, i + 1, j, i, j + 1});
        if (i + j + 1 < rate_) {
          add_triangle(face, {at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, {i + 1, j, i + 1, j + 1, i, j + 1});
        }
      }
    }
  }

  /// Index of the tessellation point at grid (i, j) of `face`, created on first use.
  int point_index(int face, int i, int j) {
    const auto key = shared_key(face, i, j);
    if (key) {
      const auto found = shared_.find(*key);
      if (found != shared_.end()) return found->second;
    }
    points_.push_back(sample_map(data_, face, Eigen::Vector2d(i, j) / rate_, scratch_).point);
    const int index = static_cast<int>(points_.size()) - 1;
    if (key) shared_.emplace(*key, index);
    return index;
  }

  Points2 points() const {
    Points2 result(static_cast<Eigen::Index>(points_.size()), 2);
    for (std::size_t p = 0; p < points_.size(); ++p) result.row(static_cast<Eigen::Index>(p)) = points_[p];
    return result;
  }
  Triangles triangles() const {
    Triangles result(static_cast<Eigen::Index>(triangles_.size()), 3);
    for (std::size_t t = 0; t < triangles_.size(); ++t) {
      for (int k = 0; k < 3; ++k) result(static_cast<Eigen::Index>(t), k) = triangles_[t][k];
    }
    return result;
  }
  std::vector<PatchTriangle> patch_triangles() const { return patch_triangles_; }

 private:
  using Key = std::tuple<int, int, int>;

  /// A control vertex is (v, v, 0); step s of rate from vertex a to b on a side is (min, max, steps from
  /// min); interior points are not shared.
  std::optional<Key> shared_key(int face, int i, int j) const {
    const Triangles& triangles = data_.surface.triangles();
    auto corner = [&](int k) { return triangles(face, k); };
    auto on_side = [&](int a, int b, int steps) -> Key {
      return a < b ? Key{a, b, steps} : Key{b, a, rate_ - steps};
    };
    if (i == 0 && j == 0) return Key{corner(0), corner(0), 0};
    if (i == rate_) return Key{corner(1), corner(1), 0};
    if (j == rate_) return Key{corner(2), corner(2), 0};
    if (j == 0) return on_side(corner(0), corner(1), i);
    if (i + j == rate_) return on_side(corner(1), corner(2), j);
    if (i == 0) return on_side(corner(2), corner(0), rate_ - j);
    return std::nullopt;
  }

  void add_triangle(int face, std::array<int, 3> corners, std::array<int, 6> grid) {
    triangles_.push_back(corners);
    PatchTriangle patch{face, {}};
    for (int k = 0; k < 3; ++k) patch.uv[k] = Eigen::Vector2d(grid[2 * k], grid[2 * k + 1]) / rate_;
    patch_triangles_.push_back(patch);
  }

  const Data& data_;
  int rate_;
  Scratch scratch_;
  std::map<Key, int> shared_;
  std::vector<Eigen::Vector2d> points_;
  std::vector<std::array<int, 3>> triangles_;
  std::vector<PatchTriangle> patch_triangles_;
};

/// Grid point (i, j) at step s of `rate` along side `side` (side_coordinate on the grid).
std::pair<int, int> side_grid_point(int side, int step, int rate) {
  switch (side) {
    case 0: return {step, 0};
    case 1: return {rate - step, step};
    default: return {0, rate - step};
  }
}

/// Tessellation points and triangles, and the outline through the tessellation points on the boundary.
void tessellate(Data& data) {
  TessellationBuilder builder(data);
  for (int face = 0; face < data.surface.face_count(); ++face) builder.add_face(face);
  data.tessellation_points = builder.points();
  data.tessellation_triangles = builder.triangles();
  data.patch_triangles = builder.patch_triangles();
  data.outline.resize(static_cast<Eigen::Index>(data.boundary.size()) * data.rate, 2);
  Eigen::Index row = 0;
  for (const FaceSide& boundary_side : data.boundary) {
    for (int step = 0; step < data.rate; ++step) {
      const auto [i, j] = side_grid_point(boundary_side.side, step, data.rate);
      data.outline.row(row++) = data.tessellation_points.row(builder.point_index(boundary_side.face, i, j));
    }
  }
}

int grid_cell(double coordinate, double origin, double cell_size, int count) {
  return std::clamp(static_cast<int>(std::floor((coordinate - origin) / cell_size)), 0, count - 1);
}

/// About one cell per triangle: a triangle then meets a few cells and a cell holds a few triangles.
TriangleGrid build_grid(const Points2& points, const Triangles& triangles) {
  TriangleGrid grid;
  grid.origin = points.colwise().minCoeff().transpose();
  const Eigen::Vector2d extent = points.colwise().maxCoeff().transpose() - grid.origin;
  grid.cell_size = std::sqrt(extent.x() * extent.y() / static_cast<double>(triangles.rows()));
  grid.columns = std::max(1, static_cast<int>(std::ceil(extent.x() / grid.cell_size)));
  grid.rows = std::max(1, static_cast<int>(std::ceil(extent.y() / grid.cell_size)));
  auto for_each_cell = [&](Eigen::Index triangle, auto&& visit) {
    Eigen::Vector2d low = points.row(triangles(triangle, 0)).transpose(), high = low;
    for (int k = 1; k < 3; ++k) {
      low = low.cwiseMin(points.row(triangles(triangle, k)).transpose());
      high = high.cwiseMax(points.row(triangles(triangle, k)).transpose());
    }
    for (int row = grid_cell(low.y(), grid.origin.y(), grid.cell_size, grid.rows);
         row <= grid_cell(high.y(), grid.origin.y(), grid.cell_size, grid.rows); ++row) {
      for (int column = grid_cell(low.x(), grid.origin.x(), grid.cell_size, grid.columns);
           column <= grid_cell(high.x(), grid.origin.x(), grid.cell_size, grid.columns); ++column) {
        visit(row * grid.columns + column);
      }
    }
  };
  grid.cell_start.assign(static_cast<std::size_t>(grid.columns * grid.rows + 1), 0);
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) for_each_cell(t, [&](int cell) { ++grid.cell_start[cell + 1]; });
  for (std::size_t cell = 1; cell < grid.cell_start.size(); ++cell) grid.cell_start[cell] += grid.cell_start[cell - 1];
  grid.cell_triangles.resize(static_cast<std::size_t>(grid.cell_start.back()));
  std::vector<int> filled(grid.cell_start.begin(), grid.cell_start.end() - 1);
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    for_each_cell(t, [&](int cell) { grid.cell_triangles[filled[cell]++] = static_cast<int>(t); });
  }
  return grid;
}

int count_folded_triangles(const Points2& points, const Triangles& triangles) {
  int folded = 0;
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    const Eigen::Vector2d a = points.row(triangles(t, 0)), b = points.row(triangles(t, 1));
    const Eigen::Vector2d c = points.row(triangles(t, 2));
    if (!((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x() > 0.0)) ++folded;
  }
  return folded;
}

double signed_area(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
}

/// ShapeDomain::least_area_ratio() of the tessellation; the full (u, v) triangle has area 1/2.
double tessellation_area_ratio(const Data& data) {
  const Points2& points = data.tessellation_points;
  const Points2& control = data.keyframe_points;
  double least = std::numeric_limits<double>::infinity();
  for (Eigen::Index t = 0; t < data.tessellation_triangles.rows(); ++t) {
    const auto corner = [&](int k) -> Eigen::Vector2d { return points.row(data.tessellation_triangles(t, k)); };
    const PatchTriangle& patch = data.patch_triangles[t];
    const auto control_corner = [&](int k) -> Eigen::Vector2d {
      return control.row(data.surface.triangles()(patch.face, k));
    };
    const double share = signed_area(control_corner(0), control_corner(1), control_corner(2)) *
                         std::abs(signed_area(patch.uv[0], patch.uv[1], patch.uv[2])) / 0.5;
    least = std::min(least, signed_area(corner(0), corner(1), corner(2)) / share);
  }
  return least;
}

/// Barycentric coordinates of x in triangle (a, b, c); all -infinity for a degenerate triangle.
Eigen::Vector3d barycentric(const Eigen::Vector2d& x, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a, ax = x - a;
  const double determinant = ab.x() * ac.y() - ab.y() * ac.x();
  if (determinant == 0.0) return Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  const double beta = (ax.x() * ac.y() - ax.y() * ac.x()) / determinant;
  const double gamma = (ab.x() * ax.y() - ab.y() * ax.x()) / determinant;
  return {1.0 - beta - gamma, beta, gamma};
}

/// Where Newton starts.
struct SearchStart {
  int face = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
};

/// Where the piecewise-linear control mesh puts parameter uv of a face: the barycentric blend of its
/// corners' keyframe points.
Eigen::Vector2d control_mesh_point(const Data& data, int face, const Eigen::Vector2d& uv) {
  const Triangles& triangles = data.surface.triangles();
  return (1.0 - uv.x() - uv.y()) * data.keyframe_points.row(triangles(face, 0)).transpose() +
         uv.x() * data.keyframe_points.row(triangles(face, 1)).transpose() +
         uv.y() * data.keyframe_points.row(triangles(face, 2)).transpose();
}

/// Starts of Newton from the tessellation triangles holding x: their face and the barycentric
/// interpolation of their corners' parameters, best first. Where the limit map folds (a layout with
/// sliver triangles can do that), x has several preimages; the preferred one is the preimage whose
/// parameter the piecewise-linear control mesh places nearest to x. That is the keyframe's own vertex
/// for x = phi_j, which other sheets of a fold are not, so keyframes always map to their e_j.
std::vector<SearchStart> starts_in_tessellation(const Data& data, const Eigen::Vector2d& x) {
  const TriangleGrid& grid = data.grid;
  const Eigen::Vector2d offset = (x - grid.origin) / grid.cell_size;
  const double slack = kBarycentricSlack * data.scale / grid.cell_size;
  if (offset.minCoeff() < -slack || offset.x() > grid.columns + slack || offset.y() > grid.rows + slack) return {};
  const int cell = grid_cell(x.y(), grid.origin.y(), grid.cell_size, grid.rows) * grid.columns +
                   grid_cell(x.x(), grid.origin.x(), grid.cell_size, grid.columns);
  std::vector<std::pair<double, SearchStart>> ranked;  // (distance of the control-mesh point, start)
  for (int entry = grid.cell_start[cell]; entry < grid.cell_start[cell + 1]; ++entry) {
    const int t = grid.cell_triangles[entry];
    const auto corner = [&](int k) -> Eigen::Vector2d {
      return data.tessellation_points.row(data.tessellation_triangles(t, k));
    };
    const Eigen::Vector3d weights = barycentric(x, corner(0), corner(1), corner(2));
    if (weights.minCoeff() < -kBarycentricSlack) continue;
    const PatchTriangle& patch = data.patch_triangles[t];
    const Eigen::Vector3d clamped = weights.cwiseMax(0.0) / weights.cwiseMax(0.0).sum();
    const Eigen::Vector2d uv = clamped[0] * patch.uv[0] + clamped[1] * patch.uv[1] + clamped[2] * patch.uv[2];
    ranked.push_back({(control_mesh_point(data, patch.face, uv) - x).norm(), {patch.face, uv}});
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<SearchStart> starts;
  for (const auto& [distance, start] : ranked) starts.push_back(start);
  return starts;
}

/// A position on the outline: boundary side (index into Data::boundary) and t along it.
struct OutlinePosition {
  int boundary_side = 0;
  double t = 0.0;
};

/// The nearest point of the outline polyline.
OutlinePosition nearest_outline_position(const Data& data, const Eigen::Vector2d& x) {
  const Eigen::Index count = data.outline.rows();
  double best_distance = std::numeric_limits<double>::infinity();
  OutlinePosition best;
  for (Eigen::Index s = 0; s < count; ++s) {
    const Eigen::Vector2d a = data.outline.row(s), b = data.outline.row((s + 1) % count);
    const Eigen::Vector2d segment = b - a;
    const double length2 = segment.squaredNorm();
    const double along = length2 > 0.0 ? std::clamp((x - a).dot(segment) / length2, 0.0, 1.0) : 0.0;
    const double distance = (a + along * segment - x).squaredNorm();
    if (distance < best_distance) {
      best_distance = distance;
      best = {static_cast<int>(s / data.rate), (static_cast<double>(s % data.rate) + along) / data.rate};
    }
  }
  return best;
}

SearchStart start_on_outline(const Data& data, const Eigen::Vector2d& x) {
  const OutlinePosition position = nearest_outline_position(data, x);
  const FaceSide& side = data.boundary[position.boundary_side];
  return {side.face, side_coordinate(side.side, position.t)};
}

/// Where a Newton step from uv leaves the parameter triangle.
struct StepExit {
  int side = -1;           ///< side crossed, -1 if the step stays in the triangle
  double fraction = 1.0;   ///< of the step, at the crossing
  bool from_side = false;  ///< uv already lies on that side (the step points straight out of it)
};

StepExit exit_of_step(const Eigen::Vector2d& uv, const Eigen::Vector2d& step) {
  // Side k as a constraint g_k >= 0: side 0 is v = 0, side 1 is u + v = 1, side 2 is u = 0.
  const std::array<double, 3> value = {uv.y(), 1.0 - uv.x() - uv.y(), uv.x()};
  const std::array<double, 3> change = {step.y(), -step.x() - step.y(), step.x()};
  StepExit exit;
  for (int side = 0; side < 3; ++side) {
    if (change[side] >= 0.0) continue;
    const double fraction = std::max(value[side], 0.0) / -change[side];
    if (fraction < exit.fraction) exit = {side, fraction, value[side] <= 1e-14};
  }
  return exit;
}

/// Newton's solution of point(face, uv) = x, from a start near it.
struct NewtonResult {
  int face = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  double residual = 0.0;
};

/// Newton iterations on the exact map, with the Jacobian [d/du d/dv] of the domain point. A step
/// leaving the face continues in the neighbour across the side it crosses, from the crossing point;
/// one leaving the domain stops on its boundary, and if the next step points out again the point lies
/// outside (the residual then stays large). A step from a side just crossed that points straight back
/// across it means the point lies on that side (to rounding): the step's part along the side is taken
/// instead, so that Newton converges along it rather than crossing back and forth.
NewtonResult solve_in_faces(const Data& data, const Eigen::Vector2d& x, SearchStart start, Scratch& scratch) {
  int face = start.face;
  Eigen::Vector2d uv = start.uv;
  MapSample at = sample_map(data, face, uv, scratch);
  int crossings = 0;
  int crossed_from = -1;  // the face the last crossing left, while uv lies on the side it crossed
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    const Eigen::Vector2d residual = x - at.point;
    if (residual.norm() <= kConvergedResidual * data.scale) break;
    Eigen::Matrix2d jacobian;
    jacobian << at.along_u, at.along_v;
    if (!(std::abs(jacobian.determinant()) > 0.0)) break;  // a fold or a degenerate point of the map
    Eigen::Vector2d step = jacobian.inverse() * residual;
    StepExit exit = exit_of_step(uv, step);
    const bool back_across = exit.side >= 0 && exit.from_side && data.neighbours[face][exit.side].face == crossed_from;
    if (back_across) {
      const Eigen::Vector2d direction = side_direction(exit.side);
      step = step.dot(direction) / direction.squaredNorm() * direction;
      exit = exit_of_step(uv, step);
      if (exit.side >= 0) step *= exit.fraction;  // slides to a corner at most
    }
    if (back_across || exit.side < 0) {
      uv += step;
      if (exit.side < 0 && !back_across) crossed_from = -1;
    } else {
      const double t = side_parameter(exit.side, uv + exit.fraction * step);
      const FaceSide across = data.neighbours[face][exit.side];
      if (across.face < 0) {
        if (exit.from_side) break;  // pushed out of the domain from its boundary
        uv = side_coordinate(exit.side, t);
      } else {
        if (++crossings > kMaxFaceCrossings) break;
        crossed_from = face;
        face = across.face;
        uv = side_coordinate(across.side, 1.0 - t);  // the neighbour runs the shared side the other way
      }
    }
    at = sample_map(data, face, uv, scratch);
    if ((back_across || exit.side < 0) && step.norm() <= kConvergedStep) break;
  }
  return {face, uv, at.point, (x - at.point).norm()};
}

/// A point of the limit boundary curve at outline parameter s: boundary side floor(s) (modulo the
/// side count) at t = s - floor(s).
struct BoundarySample {
  FaceSide side;
  Eigen::Vector2d uv;
  MapSample map;
  double slope = 0.0;  ///< (p - x) . dp/ds: half the derivative of |p - x|^2 along the outline
};

BoundarySample sample_boundary(const Data& data, double s, const Eigen::Vector2d& x, Scratch& scratch) {
  const int count = static_cast<int>(data.boundary.size());
  const double whole = std::floor(s);
  const FaceSide side = data.boundary[((static_cast<int>(whole) % count) + count) % count];
  const Eigen::Vector2d uv = side_coordinate(side.side, s - whole);
  const MapSample map = sample_map(data, side.face, uv, scratch);
  const Eigen::Vector2d direction = side_direction(side.side);
  const Eigen::Vector2d tangent = map.along_u * direction.x() + map.along_v * direction.y();
  return {side, uv, map, (map.point - x).dot(tangent)};
}

/// The nearest point of the limit boundary curve: the root of the slope of |p(s) - x|^2 bracketed
/// around the nearest outline point, by regula falsi (Illinois variant: superlinear, and safe where the
/// curve has a corner and the slope jumps there from negative to positive). Plain Newton or
/// Gauss-Newton steps overshoot for far points of a convex boundary, whose curvature they ignore.
ShapeDomain::Location snap_to_outline(const Data& data, const Eigen::Vector2d& x, Scratch& scratch) {
  const OutlinePosition start = nearest_outline_position(data, x);
  const double nearest = start.boundary_side + start.t;
  const double segment = 1.0 / data.rate;
  double low = nearest - segment, high = nearest + segment;
  BoundarySample at_low = sample_boundary(data, low, x, scratch), at_high = sample_boundary(data, high, x, scratch);
  const auto bracketed = [&] { return at_low.slope < 0.0 && at_high.slope > 0.0; };
  for (int widening = 0; widening < kMaxBracketWidening && !bracketed(); ++widening) {
    if (at_low.slope >= 0.0) at_low = sample_boundary(data, low -= segment, x, scratch);
    if (at_high.slope <= 0.0) at_high = sample_boundary(data, high += segment, x, scratch);
  }
  BoundarySample best = sample_boundary(data, nearest, x, scratch);
  if (bracketed()) {
    int kept_side = 0;  // which end stayed twice in a row (Illinois: halve its slope)
    const auto unresolved = [&] {
      return high - low > 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(high));
    };
    for (int iteration = 0; iteration < kMaxBoundaryIterations && unresolved(); ++iteration) {
      const double secant = (low * at_high.slope - high * at_low.slope) / (at_high.slope - at_low.slope);
      const double s = std::clamp(secant, low, high);
      best = sample_boundary(data, s, x, scratch);
      if (best.slope == 0.0) break;
      if (best.slope < 0.0) {
        low = s, at_low = best;
        if (kept_side == 1) at_high.slope *= 0.5;
        kept_side = 1;
      } else {
        high = s, at_high = best;
        if (kept_side == -1) at_low.slope *= 0.5;
        kept_side = -1;
      }
    }
  }
  return {best.side.face, best.uv.x(), best.uv.y(), false, best.map.point};
}

}  // namespace

ShapeDomain::ShapeDomain(const LoopSurface& surface, const Eigen::Ref<const Points2>& keyframe_points,
                         int tessellation_rate) {
  check_keyframe_points(surface, keyframe_points, tessellation_rate);
  auto data = std::make_shared<Data>(surface);
  data->keyframe_points = keyframe_points;
  check_orientation(surface.triangles(), data->keyframe_points);
  data->rate = tessellation_rate;
  data->neighbours = side_neighbours(surface.triangles());
  data->boundary = boundary_loop(surface.triangles(), data->neighbours);
  tessellate(*data);
  const Points2& points = data->tessellation_points;
  data->scale = (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
  data->centre = 0.5 * (points.colwise().maxCoeff() + points.colwise().minCoeff()).transpose();
  data->grid = build_grid(points, data->tessellation_triangles);
  data->folded_triangle_count = count_folded_triangles(points, data->tessellation_triangles);
  data->least_area_ratio = tessellation_area_ratio(*data);
  data_ = std::move(data);
}

const LoopSurface& ShapeDomain::surface() const { return data_->surface; }
const Points2& ShapeDomain::keyframe_points() const { return data_->keyframe_points; }
int ShapeDomain::tessellation_rate() const { return data_->rate; }
Points2 ShapeDomain::outline() const { return data_->outline; }
const Points2& ShapeDomain::tessellation_points() const { return data_->tessellation_points; }
const Triangles& ShapeDomain::tessellation_triangles() const { return data_->tessellation_triangles; }
int ShapeDomain::folded_triangle_count() const { return data_->folded_triangle_count; }
double ShapeDomain::least_area_ratio() const { return data_->least_area_ratio; }

Eigen::Vector2d ShapeDomain::point(int face, double u, double v) const {
  Eigen::VectorXd weights;
  data_->surface.evaluate(face, u, v, weights);
  return data_->keyframe_points.transpose() * weights;
}

ShapeDomain::Location ShapeDomain::locate(const Eigen::Vector2d& point) const {
  if (!point.allFinite()) throw std::invalid_argument("the point to locate must be finite");
  const Data& data = *data_;
  if ((point - data.centre).norm() > kFarthestLocate * data.scale) {
    std::ostringstream message;
    message << "the point to locate (" << point.x() << ", " << point.y() << ") lies more than " << kFarthestLocate
            << " domain sizes (" << data.scale << " each) from the domain: too far to snap to its outline";
    throw std::invalid_argument(message.str());
  }
  Scratch scratch;
  const auto solved_inside = [&](const SearchStart& start) -> std::optional<Location> {
    const NewtonResult solved = solve_in_faces(data, point, start, scratch);
    if (solved.residual > kInsideResidual * data.scale) return std::nullopt;
    return Location{solved.face, solved.uv.x(), solved.uv.y(), true, solved.point};
  };
  for (const SearchStart& start : starts_in_tessellation(data, point)) {
    if (const auto location = solved_inside(start)) return *location;
  }
  // Outside the tessellation the point may still lie in the sliver between the outline polyline and
  // the limit boundary curve: Newton from the nearest outline point finds it or fails.
  if (const auto location = solved_inside(start_on_outline(data, point))) return *location;
  return snap_to_outline(data, point, scratch);
}

Eigen::VectorXd ShapeDomain::weights_at(const Eigen::Vector2d& point) const {
  const Location location = locate(point);
  Eigen::VectorXd weights;
  data_->surface.evaluate(location.face, location.u, location.v, weights);
  return weights;
}

}  // namespace shape_manifold
