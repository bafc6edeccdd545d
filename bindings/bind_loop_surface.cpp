/// @file bind_loop_surface.cpp
/// The Loop surface and its 2D domain: InterpolationMode, LoopSurfaceOptions, LoopSurface and ShapeDomain
/// (with its named tuple ShapeDomain.Location). Both classes are immutable, so their arrays are read-only views
/// or copies.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/loop_surface.h"
#include "shape_manifold/shape_domain.h"

#include <string>

namespace shape_manifold::bindings {
namespace {

/// A C-ordered copy of a (column-major) matrix.
py::array matrix_array(const Eigen::MatrixXd& matrix) {
  const py::ssize_t rows = matrix.rows(), columns = matrix.cols();
  return owning_array(RowMatrix(matrix), {rows, columns});
}

py::array vector_array(Eigen::VectorXd vector) {
  const py::ssize_t size = vector.size();
  return owning_array(std::move(vector), {size});
}

py::array point_array(const Eigen::Vector2d& point) { return vector_array(Eigen::VectorXd(point)); }

Eigen::Vector2d domain_point(const ArrayLike& point) { return vector_view(point, "point", {"2", 2}).map; }

LoopSurface make_surface(int vertex_count, const ArrayLike& triangles, const LoopSurfaceOptions& options) {
  require_shape(triangles, "triangles", {{"#T", -1}, {"3", 3}});
  const std::vector<int> corners = index_vector(triangles, "triangles");
  return LoopSurface(vertex_count, Eigen::Map<const Triangles>(corners.data(), triangles.shape(0), 3), options);
}

py::tuple evaluate_surface(const LoopSurface& surface, int face, double u, double v) {
  Eigen::VectorXd weights, du, dv;
  surface.evaluate(face, u, v, weights, &du, &dv);
  return py::make_tuple(vector_array(std::move(weights)), vector_array(std::move(du)), vector_array(std::move(dv)));
}

ShapeDomain make_domain(const LoopSurface& surface, const ArrayLike& keyframe_points, int tessellation_rate) {
  require_shape(keyframe_points, "keyframe_points", {{"n", surface.vertex_count()}, {"2", 2}});
  const Float64Array data = float64_array(keyframe_points, "keyframe_points");
  return ShapeDomain(surface, Eigen::Map<const Points2>(data.data(), data.shape(0), 2), tessellation_rate);
}

std::string options_repr(const LoopSurfaceOptions& o) {
  return "LoopSurfaceOptions(interpolation=" + std::string(py::str(py::cast(o.interpolation))) +
         ", progressive_steps=" + std::to_string(o.progressive_steps) + ")";
}

void bind_options(py::module_& module) {
  py::enum_<InterpolationMode>(module, "InterpolationMode", "How the control points are made from the keyframes.")
      .value("Exact", InterpolationMode::Exact,
             "control points B^-1 Q: the limit surface passes through every keyframe")
      .value("Progressive", InterpolationMode::Progressive,
             "paper eq (3): T steps of progressive interpolation, leaving the residual (I - B)^(T+1) Q");
  const LoopSurfaceOptions defaults;
  py::class_<LoopSurfaceOptions>(module, "LoopSurfaceOptions", "Settings of a LoopSurface.")
      .def(py::init([](InterpolationMode interpolation, int progressive_steps) {
             return LoopSurfaceOptions{interpolation, progressive_steps};
           }),
           py::kw_only(), py::arg("interpolation") = defaults.interpolation,
           py::arg("progressive_steps") = defaults.progressive_steps,
           "Options from keywords; every field defaults to the core's default (Exact, 5 steps).")
      .def_readwrite("interpolation", &LoopSurfaceOptions::interpolation,
                     "InterpolationMode: Exact (B^-1 Q) or Progressive (paper eq (3))")
      .def_readwrite("progressive_steps", &LoopSurfaceOptions::progressive_steps,
                     "steps T of progressive interpolation (the paper uses 5), >= 0; ignored in exact mode")
      .def("__repr__", &options_repr);
}

void bind_surface(py::module_& module) {
  py::class_<LoopSurface>(module, "LoopSurface",
                          "Loop subdivision surface over a triangle control mesh whose vertices are the keyframes, "
                          "as weights over keyframes: a surface point is sum_j c_j Q_j. Face f is parameterised by "
                          "(u, v), u, v >= 0, u + v <= 1, with its corners 0, 1, 2 at (0, 0), (1, 0), (0, 1).")
      .def(py::init(&make_surface), py::arg("vertex_count"), py::arg("triangles"),
           py::arg("options") = LoopSurfaceOptions(),
           "Builds over (#T, 3) integer triangles, consistently oriented, on vertex_count >= 3 keyframes, each on "
           "a triangle. Raises ValueError on bad triangles or options, RuntimeError if the keyframes cannot be "
           "interpolated (singular B) or progressive interpolation would diverge.")
      .def_property_readonly("vertex_count", &LoopSurface::vertex_count, "n, the keyframes (control vertices)")
      .def_property_readonly("face_count", &LoopSurface::face_count, "#T, the control triangles")
      .def_property_readonly(
          "triangles",
          [](const py::object& self) {
            const Triangles& t = self.cast<const LoopSurface&>().triangles();
            return readonly_view(t.data(), {t.rows(), 3}, self);
          },
          "(#T, 3) int32 control triangles (read-only view)")
      .def_property_readonly(
          "options", [](const LoopSurface& s) { return s.options(); }, "LoopSurfaceOptions in force (a copy)")
      .def("evaluate", &evaluate_surface, py::arg("face"), py::arg("u"), py::arg("v"),
           "(weights, du, dv), each (n,) float64: weights over keyframes of the limit point at (u, v) of face "
           "(sum 1) and of its derivatives d/du, d/dv (sum 0). Raises ValueError for a face outside [0, #T) or "
           "(u, v) outside u >= 0, v >= 0, u + v <= 1.")
      .def_property_readonly(
          "limit_matrix", [](const LoopSurface& s) { return matrix_array(s.limit_matrix()); },
          "(n, n) B: row i is the limit-position mask of control vertex i (a copy)")
      .def_property_readonly(
          "control_matrix", [](const LoopSurface& s) { return matrix_array(s.control_matrix()); },
          "(n, n) M: control points = M @ keyframes; B^-1, or sum_{t<=T} (I - B)^t (a copy)")
      .def_property_readonly("interpolation_residual", &LoopSurface::interpolation_residual,
                             "max |B M - I|: ~1e-15 exact, the leftover (I - B)^(T+1) of progressive mode")
      .def("vertex_location", &LoopSurface::vertex_location, py::arg("vertex"),
           "(face, u, v) of a control vertex: a corner of the lowest-numbered face containing it. Raises "
           "ValueError for a vertex outside [0, n).");
}

void bind_domain(py::module_& module) {
  py::class_<ShapeDomain> domain(module, "ShapeDomain",
                                 "The 2D domain of a LoopSurface over the keyframe points (paper 4.3): the limit "
                                 "surface of the control mesh in the plane, with point location (inverse map).");
  // A named tuple: readable fields, and `face, u, v, inside, point = domain.locate(p)` unpacks.
  const py::object location_type = py::module_::import("collections").attr("namedtuple")(
      "Location", py::make_tuple("face", "u", "v", "inside", "point"));
  location_type.attr("__doc__") =
      "Where a 2D point lies in the domain: control face, parameters u and v in it, inside (False if the point "
      "lay outside the domain and was snapped to its outline) and the (2,) domain point at (face, u, v).";
  location_type.attr("__module__") = module.attr("__name__");
  location_type.attr("__qualname__") = "ShapeDomain.Location";
  domain.attr("Location") = location_type;
  domain
      .def(py::init(&make_domain), py::arg("surface"), py::arg("keyframe_points"), py::arg("tessellation_rate") = 16,
           "Builds over the surface (whose data it shares) and (n, 2) keyframe points; tessellation_rate in [1, 256] "
           "segments per control edge. Raises ValueError on a wrong shape, non-finite points or ones above 1e30 in "
           "magnitude, a degenerate or "
           "clockwise control triangle, or a control mesh that is not a disk.")
      .def_property_readonly("surface", &ShapeDomain::surface, py::return_value_policy::reference_internal,
                             "the LoopSurface this domain inverts")
      .def_property_readonly(
          "keyframe_points",
          [](const py::object& self) {
            const Points2& p = self.cast<const ShapeDomain&>().keyframe_points();
            return readonly_view(p.data(), {p.rows(), 2}, self);
          },
          "(n, 2) keyframe points (read-only view)")
      .def_property_readonly("tessellation_rate", &ShapeDomain::tessellation_rate, "segments per control edge")
      .def(
          "point", [](const ShapeDomain& d, int face, double u, double v) { return point_array(d.point(face, u, v)); },
          py::arg("face"), py::arg("u"), py::arg("v"),
          "(2,) domain point at (u, v) of a control face. Raises ValueError as LoopSurface.evaluate().")
      .def(
          "locate",
          [location_type](const ShapeDomain& d, const ArrayLike& point) {
            const ShapeDomain::Location l = d.locate(domain_point(point));
            return location_type(l.face, l.u, l.v, l.inside, point_array(l.point));
          },
          py::arg("point"),
          "ShapeDomain.Location (face, u, v, inside, point) of a (2,) point, a named tuple. Outside points snap to "
          "the nearest point of the outline (inside False). Raises ValueError for a NaN or infinite coordinate, or "
          "a point more than 1e6 domain sizes from the domain (too far to tell its nearest outline point).")
      .def(
          "weights_at",
          [](const ShapeDomain& d, const ArrayLike& point) { return vector_array(d.weights_at(domain_point(point))); },
          py::arg("point"),
          "(n,) weights over keyframes (sum 1) at a (2,) point; outside points snap to the outline, keyframe j's "
          "point gives e_j (exact mode).")
      .def(
          "outline",
          [](const ShapeDomain& d) {
            Points2 outline = d.outline();
            const py::ssize_t rows = outline.rows();
            return owning_array(std::move(outline), {rows, 2});
          },
          "(m, 2) counter-clockwise boundary polyline, closed (the last point joins the first, not repeated)")
      .def_property_readonly(
          "tessellation_points",
          [](const py::object& self) {
            const Points2& p = self.cast<const ShapeDomain&>().tessellation_points();
            return readonly_view(p.data(), {p.rows(), 2}, self);
          },
          "(#P, 2) float64 points of the tessellation, shared between faces, for drawing (read-only view)")
      .def_property_readonly(
          "tessellation_triangles",
          [](const py::object& self) {
            const Triangles& t = self.cast<const ShapeDomain&>().tessellation_triangles();
            return readonly_view(t.data(), {t.rows(), 3}, self);
          },
          "(#T * rate^2, 3) int32 triangles of the tessellation, for drawing (read-only view)")
      .def_property_readonly("folded_triangle_count", &ShapeDomain::folded_triangle_count,
                             "clockwise or degenerate tessellation triangles: 0 unless the domain map folds over "
                             "itself (sliver control triangles can cause it); there nearby points may locate on "
                             "different sheets")
      .def_property_readonly("least_area_ratio", &ShapeDomain::least_area_ratio,
                             "least ratio over the tessellation triangles of a triangle's area to its share of its "
                             "control triangle's area in the keyframe points: 1 where the map is affine, <= 0 where "
                             "it folds, near 0 where it nearly folds and weights change steeply");
}

}  // namespace

void bind_loop_surface(py::module_& module) {
  bind_options(module);
  bind_surface(module);
  bind_domain(module);
}

}  // namespace shape_manifold::bindings
