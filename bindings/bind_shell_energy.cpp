/// @file bind_shell_energy.cpp
/// shell_energy: how well positions realise a (possibly blended) feature vector.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/shell_energy.h"

namespace shape_manifold::bindings {
namespace {

double energy_of(const MeshTopology& topology, const ArrayLike& positions, const ArrayLike& features,
                 double bending_weight, double area_weight) {
  const auto points = points_view(positions, "positions", {"#V", topology.vertex_count()});
  const auto target = vector_view(features, "features", {"2#E", 2 * static_cast<py::ssize_t>(topology.edge_count())});
  return shell_energy(topology, points.map, target.map, bending_weight, area_weight);
}

}  // namespace

void bind_shell_energy(py::module_& module) {
  module.def("shell_energy", &energy_of, py::arg("topology"), py::arg("positions"), py::arg("features"),
             py::arg("bending_weight") = ShellEnergy::kDefaultBendingWeight,
             py::arg("area_weight") = ShellEnergy::kDefaultAreaWeight,
             "Discrete-shell energy of (#V, 3) positions against a (2#E,) feature vector: "
             "sum_e (l_e - L_e)^2 / L_e^2 + bending_weight * sum_interior (L_e^2 / A_e) (theta_e - Theta_e)^2 "
             "+ area_weight * sum_t (|T_t| - A_t)^2 / A_t^2 (A_t: the target triangle areas from the lengths), "
             "scale-free; 0 when the positions realise the features exactly. Raises ValueError on wrong sizes, "
             "non-finite input or a negative weight.");
}

}  // namespace shape_manifold::bindings
