/// @file bind_shape_layout.cpp
/// Keyframes in the plane: LayoutMethod, LayoutOptions, compute_layout, delaunay_triangulation, relax_layout.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/control_mesh.h"
#include "shape_manifold/layout_relaxation.h"
#include "shape_manifold/shape_layout.h"

#include <string>
#include <utility>

namespace shape_manifold::bindings {
namespace {

LayoutOptions make_options(LayoutMethod method, int neighbours, double regularization, std::vector<int> order,
                           bool closed) {
  LayoutOptions options;
  options.method = method;
  options.neighbours = neighbours;
  options.regularization = regularization;
  options.order = std::move(order);
  options.closed = closed;
  return options;
}

std::string options_repr(const LayoutOptions& o) {
  return "LayoutOptions(method=" + std::string(py::str(py::cast(o.method))) + ", neighbours=" +
         std::to_string(o.neighbours) + ", regularization=" + std::string(py::repr(py::cast(o.regularization))) + ")";
}

py::array layout_of(const ArrayLike& features, const LayoutOptions& options) {
  const auto stack = stack_view(features, "features", {{"n", -1}, {"d", -1}});
  Points2 layout;
  {
    py::gil_scoped_release release;  // the distances of n long feature vectors touch no Python object
    layout = compute_layout(stack.map, options);
  }
  const py::ssize_t rows = layout.rows();
  return owning_array(std::move(layout), {rows, 2});
}

py::array triangulation_of(const ArrayLike& points) {
  require_shape(points, "points", {{"n", -1}, {"2", 2}});
  const Float64Array data = float64_array(points, "points");
  Triangles triangles = delaunay_triangulation(Eigen::Map<const Points2>(data.data(), data.shape(0), 2));
  const py::ssize_t rows = triangles.rows();
  return owning_array(std::move(triangles), {rows, 3});
}

py::array relaxed_layout_of(const ArrayLike& points, const ArrayLike& triangles) {
  require_shape(points, "points", {{"n", -1}, {"2", 2}});
  require_shape(triangles, "triangles", {{"#T", -1}, {"3", 3}});
  const Float64Array point_data = float64_array(points, "points");
  const std::vector<int> corners = index_vector(triangles, "triangles");
  Points2 relaxed = relax_layout(Eigen::Map<const Points2>(point_data.data(), point_data.shape(0), 2),
                                 Eigen::Map<const Triangles>(corners.data(), triangles.shape(0), 3));
  const py::ssize_t rows = relaxed.rows();
  return owning_array(std::move(relaxed), {rows, 2});
}

void bind_method(py::module_& module) {
  py::enum_<LayoutMethod>(module, "LayoutMethod", "Dimension reduction placing the keyframes in the plane.")
      .value("LLE", LayoutMethod::LLE, "locally linear embedding, the paper's choice (eqs (1)-(2))")
      .value("Isomap", LayoutMethod::Isomap, "geodesic distances in the neighbour graph, then classical MDS")
      .value("LTSA", LayoutMethod::LTSA, "local tangent space alignment")
      .value("Sequence", LayoutMethod::Sequence,
             "keyframes in LayoutOptions.order at equal steps round a circle (closed) or along three quarters of it: a "
             "sequence through them runs along the domain's rim in order");
}

void bind_options(py::module_& module) {
  const LayoutOptions defaults;
  py::class_<LayoutOptions>(module, "LayoutOptions", "Settings of compute_layout().")
      .def(py::init(&make_options), py::kw_only(), py::arg("method") = defaults.method,
           py::arg("neighbours") = defaults.neighbours, py::arg("regularization") = defaults.regularization,
           py::arg("order") = defaults.order, py::arg("closed") = defaults.closed,
           "Options from keywords; every field defaults to the core's default.")
      .def_readwrite("method", &LayoutOptions::method, "LayoutMethod: LLE (the paper's), Isomap or LTSA")
      .def_readwrite("neighbours", &LayoutOptions::neighbours,
                     "neighbours k per keyframe; 0: ceil(n / 2). Clamped to [2, n - 1] ([3, n - 1] for LTSA) and "
                     "grown until the neighbour graph is connected")
      .def_readwrite("regularization", &LayoutOptions::regularization,
                     "LLE: fraction of its trace added to each local Gram matrix's diagonal")
      .def_readwrite("order", &LayoutOptions::order,
                     "Sequence: keyframe indices in visiting order, each exactly once (empty: index order)")
      .def_readwrite("closed", &LayoutOptions::closed, "Sequence: the order closes into a cycle (a full circle)")
      .def("__repr__", &options_repr);
}

}  // namespace

void bind_shape_layout(py::module_& module) {
  bind_method(module);
  bind_options(module);
  module.def("compute_layout", &layout_of, py::arg("features"), py::arg("options") = LayoutOptions(),
             "(n, 2) float64 positions in the plane of n >= 3 keyframes, rows of features (n, d), e.g. "
             "pose_features(): similar shapes lie close. Normalised: centred, principal axis along x, RMS radius "
             "1, keyframe 0 at x <= 0, the first point off the x axis at y > 0. Falls back to PCA where the "
             "method's embedding collapses. Raises ValueError for n < 3, NaN or infinite features, duplicate "
             "keyframes (naming both), bad options, or keyframes on a line in shape space. Releases the GIL.");
  module.def("delaunay_triangulation", &triangulation_of, py::arg("points"),
             "(#T, 3) int32 counter-clockwise Delaunay triangles over (n, 2) points, each starting at its lowest "
             "index, rows sorted. Raises ValueError for fewer than 3 points, NaN or infinite coordinates or ones "
             "above 1e30 in magnitude, points spanning less than 1e-100 (too small a scale), coincident points "
             "(naming both) or collinear points.");
  module.def("relax_layout", &relaxed_layout_of, py::arg("points"), py::arg("triangles"),
             "(n, 2) float64 new positions of the n points of a triangulated disk (#T, 3), e.g. "
             "delaunay_triangulation(points): its triangles as close to equilateral as the connectivity allows "
             "(symmetric Dirichlet energy from a Tutte start), then fitted to points by a similarity, so the "
             "domain over them does not fold. Triangles the points draw clockwise give the mirror image: the result "
             "keeps their winding. Raises ValueError for non-finite points, bad indices or triangles "
             "that do not form a disk.");
}

}  // namespace shape_manifold::bindings
