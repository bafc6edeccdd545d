/// @file bind_mesh_features.cpp
/// Features of poses: dihedral_angle, mesh_features and pose_features.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/mesh_features.h"

#include <string>

namespace shape_manifold::bindings {
namespace {

double checked_dihedral_angle(const MeshTopology& topology, const ArrayLike& positions, int edge) {
  // The core indexes its edge arrays with `edge` unchecked.
  if (edge < 0 || edge >= topology.edge_count()) {
    throw py::value_error("edge " + std::to_string(edge) + " is outside [0, " + std::to_string(topology.edge_count()) +
                          ")");
  }
  const auto points = points_view(positions, "positions", {"#V", topology.vertex_count()});
  return dihedral_angle(topology, points.map, edge);
}

py::array features_of_pose(const MeshTopology& topology, const ArrayLike& positions) {
  const auto points = points_view(positions, "positions", {"#V", topology.vertex_count()});
  return owning_array(mesh_features(topology, points.map), {2 * static_cast<py::ssize_t>(topology.edge_count())});
}

py::array features_of_poses(const MeshTopology& topology, const ArrayLike& poses) {
  const auto stack = stack_view(poses, "poses", {{"n", -1}, {"#V", topology.vertex_count()}, {"3", 3}});
  RowMatrix features;
  {
    py::gil_scoped_release release;  // a long loop over poses that touches no Python object
    features = pose_features(topology, stack.map);
  }
  const py::ssize_t rows = features.rows(), columns = features.cols();
  return owning_array(std::move(features), {rows, columns});
}

}  // namespace

void bind_mesh_features(py::module_& module) {
  module.def("dihedral_angle", &checked_dihedral_angle, py::arg("topology"), py::arg("positions"), py::arg("edge"),
             "Signed dihedral angle (radians, in (-pi, pi]) of one edge at (#V, 3) positions: the angle turning the "
             "normal of edge_triangles[edge, 0] into that of edge_triangles[edge, 1] about the edge; convex folds "
             "are positive, 0 is flat. Edges that are not Interior return 0. Raises ValueError for an edge outside "
             "[0, #E) or a NaN, infinite or too large coordinate (magnitude above 1e30).");
  module.def("mesh_features", &features_of_pose, py::arg("topology"), py::arg("positions"),
             "Feature vector (2#E,) float64 of one pose, (#V, 3) positions: the dihedral angles of edges 0..#E-1, "
             "then their lengths. Raises ValueError on a wrong shape or a NaN, infinite or too large coordinate "
             "(magnitude above 1e30).");
  module.def("pose_features", &features_of_poses, py::arg("topology"), py::arg("poses"),
             "Feature vectors (n, 2#E) float64 of a stack of poses (n, #V, 3), each edge's angle unwrapped across "
             "the poses onto an arc holding them (the shortest, or where neighbouring edges turn alike one that "
             "does not pass +-pi or one within a half turn; the one that does not pass +-pi where that makes every pose "
             "close the rings of triangles round the edge's ends alike), so that blends never jump by 2 pi. Raises ValueError "
             "naming the pose for a NaN, infinite or too large coordinate (magnitude above 1e30). Releases the GIL.");
}

}  // namespace shape_manifold::bindings
