/// @file bind_rigid_alignment.cpp
/// Rigid fits: RigidMotion, fit_rigid_motion, align_pieces, max_distance_after_alignment and
/// bounding_box_diagonal.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/rigid_alignment.h"

#include <string>
#include <vector>

namespace shape_manifold::bindings {
namespace {

RigidMotion fit_motion(const ArrayLike& source, const ArrayLike& target, const std::optional<ArrayLike>& weights,
                       const std::optional<ArrayLike>& rows) {
  const auto from = points_view(source, "source", {"n", -1});
  const py::ssize_t n = from.map.rows();
  const auto to = points_view(target, "target", {"n", n});
  const Eigen::VectorXd w = optional_weights(weights, "weights", {"n", n});
  std::vector<int> selected;
  if (rows) {
    require_shape(*rows, "rows", {{"k", -1}});
    selected = index_vector(*rows, "rows");
    // The core reads the listed rows unchecked, and takes an empty list to mean all rows.
    require_indices_below(selected, static_cast<int>(n), "rows");
    if (selected.empty()) throw py::value_error("rows must list at least one row (pass None for all rows)");
  }
  return fit_rigid_motion(from.map, to.map, w, selected);
}

py::array aligned_pieces(const MeshTopology& topology, const ArrayLike& positions, const ArrayLike& reference,
                         const std::optional<ArrayLike>& weights) {
  const py::ssize_t V = topology.vertex_count();
  Points moved = points_view(positions, "positions", {"#V", V}).map;  // a copy: the input stays untouched
  const auto target = points_view(reference, "reference", {"#V", V});
  align_pieces(topology, moved, target.map, optional_weights(weights, "weights", {"#V", V}));
  return owning_array(std::move(moved), {V, 3});
}

double aligned_distance(const ArrayLike& a, const ArrayLike& b) {
  const auto first = points_view(a, "a", {"n", -1});
  const auto second = points_view(b, "b", {"n", first.map.rows()});
  return max_distance_after_alignment(first.map, second.map);
}

double box_diagonal(const ArrayLike& points) { return bounding_box_diagonal(points_view(points, "points", {"n", -1}).map); }

/// Nested lists print every digit, unlike Eigen's stream formats.
std::string motion_repr(const RigidMotion& m) {
  std::vector<std::vector<double>> rotation(3, std::vector<double>(3));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rotation[i][j] = m.rotation(i, j);
  }
  const std::vector<double> translation(m.translation.data(), m.translation.data() + 3);
  return "RigidMotion(rotation=" + std::string(py::repr(py::cast(rotation))) +
         ", translation=" + std::string(py::repr(py::cast(translation))) + ")";
}

void bind_motion(py::module_& module) {
  py::class_<RigidMotion>(module, "RigidMotion", "Proper rigid motion x -> rotation @ x + translation.")
      .def(py::init<>(), "The identity.")
      .def_property_readonly(
          "rotation",
          [](const RigidMotion& m) {
            const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> rotation = m.rotation;
            return owning_array(rotation, {3, 3});
          },
          "(3, 3) float64 rotation, determinant +1 (a copy)")
      .def_property_readonly(
          "translation", [](const RigidMotion& m) { return owning_array(Eigen::Vector3d(m.translation), {3}); },
          "(3,) float64 translation (a copy)")
      .def(
          "apply",
          [](const RigidMotion& m, const ArrayLike& points) {
            const auto view = points_view(points, "points", {"n", -1});
            Points moved = (view.map * m.rotation.transpose()).rowwise() + m.translation.transpose();
            const py::ssize_t rows = moved.rows();
            return owning_array(std::move(moved), {rows, 3});
          },
          py::arg("points"), "The (n, 3) points moved by this motion, as a new array.")
      .def("__repr__", &motion_repr);
}

}  // namespace

void bind_rigid_alignment(py::module_& module) {
  bind_motion(module);
  module.def("fit_rigid_motion", &fit_motion, py::arg("source"), py::arg("target"), py::arg("weights") = py::none(),
             py::arg("rows") = py::none(),
             "The proper RigidMotion minimising sum_i w_i |R source_i + t - target_i|^2 over (n, 3) source and "
             "target, with (n,) non-negative weights (None: all 1) over the listed row indices (None: all rows). "
             "Degenerate targets still give a proper rotation; zero total weight gives the identity.");
  module.def("align_pieces", &aligned_pieces, py::arg("topology"), py::arg("positions"), py::arg("reference"),
             py::arg("weights") = py::none(),
             "A copy of (#V, 3) positions with each connected piece moved by its own rigid fit onto the (#V, 3) "
             "reference; loose vertices take the reference position. weights: (#V,) non-negative or None (all 1).");
  module.def("max_distance_after_alignment", &aligned_distance, py::arg("a"), py::arg("b"),
             "Largest vertex distance between (n, 3) arrays a and b after the best rigid fit of a onto b: the error "
             "measure of a reconstruction.");
  module.def("bounding_box_diagonal", &box_diagonal, py::arg("points"),
             "Length of the diagonal of the axis-aligned bounding box of (n, 3) points (0 for none). Raises "
             "ValueError on a NaN or infinite coordinate or one above 1e30 in magnitude.");
}

}  // namespace shape_manifold::bindings
