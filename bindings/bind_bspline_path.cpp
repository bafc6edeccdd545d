/// @file bind_bspline_path.cpp
/// PathSpacing and InterpolatingSpline: the cubic B-spline path through the artist's points (paper
/// section 4.3.1). The spline changes with every edit, so its arrays are returned as copies, never as
/// views that an edit would leave dangling.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/bspline_path.h"

#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace shape_manifold::bindings {
namespace {

/// A (2,) point of the 2D domain.
Eigen::Vector2d point_from(const ArrayLike& input, const char* name) {
  require_shape(input, name, {{"2", 2}});
  const Float64Array data = float64_array(input, name);
  return {data.at(0), data.at(1)};
}

InterpolatingSpline spline_from(const std::optional<ArrayLike>& points, bool closed) {
  if (!points) return InterpolatingSpline(Points2(0, 2), closed);
  require_shape(*points, "points", {{"n", -1}, {"2", 2}});
  const Float64Array data = float64_array(*points, "points");
  return InterpolatingSpline(Eigen::Map<const Points2>(data.data(), data.shape(0), 2), closed);
}

py::array points_array(Points2 points) {
  const py::ssize_t rows = points.rows();
  return owning_array(std::move(points), {rows, 2});
}

py::array vector2_array(Eigen::Vector2d vector) { return owning_array(std::move(vector), {2}); }

std::string spline_repr(const InterpolatingSpline& spline) {
  std::ostringstream text;
  text << "InterpolatingSpline(point_count=" << spline.point_count()
       << ", closed=" << (spline.closed() ? "True" : "False") << ", length=" << spline.length() << ")";
  return text.str();
}

void bind_path_spacing(py::module_& module) {
  py::enum_<PathSpacing>(module, "PathSpacing", "How InterpolatingSpline.sample() places its samples.")
      .value("Parameter", PathSpacing::Parameter,
             "equal steps of the curve parameter s: every segment gets the same share of samples")
      .value("ArcLength", PathSpacing::ArcLength, "equal steps of arc length: constant speed along the curve")
      .value("ShapeChange", PathSpacing::ShapeChange,
             "equal steps of shape change (ShapeManifold.path_parameters / sequence_parameters only): equal keyframe "
             "gaps give even motion");
}

void bind_spline_edits(py::class_<InterpolatingSpline>& spline) {
  spline
      .def(
          "append", [](InterpolatingSpline& s, const ArrayLike& point) { s.append(point_from(point, "point")); },
          py::arg("point"), "Appends a (2,) point at the end of the path. Raises ValueError if it is not finite.")
      .def("remove_last", &InterpolatingSpline::remove_last,
           "Deletes the last point. Raises ValueError if the path has no points.")
      .def(
          "move_point",
          [](InterpolatingSpline& s, int index, const ArrayLike& point) {
            s.move_point(index, point_from(point, "point"));
          },
          py::arg("index"), py::arg("point"),
          "Moves point `index` to the (2,) `point`. Raises ValueError for an index outside [0, point_count) "
          "or a point that is not finite.")
      .def("insert_on_curve", &InterpolatingSpline::insert_on_curve, py::arg("parameter"),
           "Adds the curve point at s = parameter as a user point between its neighbours and returns its index, "
           "floor(parameter) + 1; a parameter at a user point adds nothing and returns that point's index. "
           "Raises ValueError as evaluate().");
}

void bind_spline_queries(py::class_<InterpolatingSpline>& spline) {
  spline
      .def(
          "nearest_parameter",
          [](const InterpolatingSpline& s, const ArrayLike& point) {
            return s.nearest_parameter(point_from(point, "point"));
          },
          py::arg("point"),
          "Parameter s of the curve point closest to the (2,) point (global minimum; ties go to the smaller s). "
          "Raises ValueError if the path has no points or the point is not finite.")
      .def(
          "evaluate",
          [](const InterpolatingSpline& s, double parameter) { return vector2_array(s.evaluate(parameter)); },
          py::arg("parameter"),
          "(2,) curve point at s in [0, segment_count]; exactly point i at s = i. Raises ValueError if the path "
          "has no points or s is outside [0, segment_count].")
      .def(
          "derivative",
          [](const InterpolatingSpline& s, double parameter, int order) {
            return vector2_array(s.derivative(parameter, order));
          },
          py::arg("parameter"), py::arg("order") = 1,
          "(2,) derivative of order 1 .. 3 with respect to s; at an interior knot the segment starting there. "
          "Raises ValueError as evaluate() or for an order outside 1 .. 3.")
      .def(
          "sample",
          [](const InterpolatingSpline& s, int count, PathSpacing spacing) {
            return points_array(s.sample(count, spacing));
          },
          py::arg("count"), py::arg("spacing") = PathSpacing::Parameter,
          "(count, 2) points from the start to the end (closed: the start is not repeated at the end), at equal "
          "steps of s or of arc length. Raises ValueError if the path has no points or count < 1.")
      .def(
          "sample_parameters",
          [](const InterpolatingSpline& s, int count, PathSpacing spacing) {
            return vector_array(s.sample_parameters(count, spacing));
          },
          py::arg("count"), py::arg("spacing") = PathSpacing::Parameter,
          "(count,) float64 parameters s of sample(count, spacing). Same failures as sample().")
      .def(
          "sample_per_segment",
          [](const InterpolatingSpline& s, int frames_per_segment) {
            return points_array(s.sample_per_segment(frames_per_segment));
          },
          py::arg("frames_per_segment"),
          "(segment_count * frames_per_segment (+ 1 if open), 2) points at equal steps of s within each segment: "
          "point i is exactly row i * frames_per_segment. Raises ValueError if the path has no points or "
          "frames_per_segment < 1.");
}

}  // namespace

void bind_bspline_path(py::module_& module) {
  bind_path_spacing(module);
  py::class_<InterpolatingSpline> spline(
      module, "InterpolatingSpline",
      "Uniform cubic B-spline through the user's points (paper eq. 4), open with natural ends or closed and C2 "
      "at the seam. Point i sits at parameter s = i; s runs over [0, segment_count]. Every edit re-solves the "
      "control points.");
  spline
      .def(py::init(&spline_from), py::arg("points") = py::none(), py::arg("closed") = false,
           "Path through the rows of (n, 2) points (None: no points yet). Raises ValueError on a wrong shape or "
           "a coordinate that is NaN or infinite.")
      .def_property_readonly(
          "points", [](const InterpolatingSpline& s) { return points_array(s.points()); },
          "(n, 2) float64 user points (a copy)")
      .def_property("closed", &InterpolatingSpline::closed, &InterpolatingSpline::set_closed,
                    "whether the path runs from the last point back to the first (setting it re-solves)")
      .def_property_readonly("point_count", &InterpolatingSpline::point_count, "number of user points n")
      .def_property_readonly("segment_count", &InterpolatingSpline::segment_count,
                             "cubic segments: n - 1 open, n closed, 0 without points")
      .def_property_readonly(
          "control_points", [](const InterpolatingSpline& s) { return points_array(s.control_points()); },
          "(segment_count + 3, 2) float64 control points q of eq. (4) (a copy): segment i uses rows i .. i + 3 "
          "and point i = (q[i] + 4 q[i+1] + q[i+2]) / 6")
      .def_property_readonly("length", &InterpolatingSpline::length, "arc length of the whole path")
      .def("__repr__", &spline_repr);
  bind_spline_edits(spline);
  bind_spline_queries(spline);
}

}  // namespace shape_manifold::bindings
