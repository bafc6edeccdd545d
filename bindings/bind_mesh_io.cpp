/// @file bind_mesh_io.cpp
/// Mesh files: read_mesh and write_obj.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/mesh_io.h"

#include <pybind11/stl/filesystem.h>

#include <cerrno>
#include <filesystem>
#include <system_error>

namespace shape_manifold::bindings {
namespace {

py::tuple read_mesh_arrays(const std::filesystem::path& path) {
  std::error_code unknown;
  if (!std::filesystem::exists(path, unknown) && !unknown) {   // Python's error for it, as open() raises
    errno = ENOENT;
    PyErr_SetFromErrnoWithFilenameObject(PyExc_FileNotFoundError, py::str(path.string()).ptr());
    throw py::error_already_set();
  }
  PolygonMesh mesh = read_mesh(path.string());
  const py::ssize_t V = mesh.positions.rows();
  const auto corners = static_cast<py::ssize_t>(mesh.corner_vertices.size());
  const auto polygons = static_cast<py::ssize_t>(mesh.polygon_sizes.size());
  return py::make_tuple(owning_array(std::move(mesh.positions), {V, 3}),
                        owning_array(std::move(mesh.corner_vertices), {corners}),
                        owning_array(std::move(mesh.polygon_sizes), {polygons}));
}

void write_obj_arrays(const std::filesystem::path& path, const ArrayLike& positions, const ArrayLike& corner_vertices,
                      const ArrayLike& polygon_sizes) {
  const auto points = points_view(positions, "positions", {"#V", -1});
  require_shape(corner_vertices, "corner_vertices", {{"#corners", -1}});
  require_shape(polygon_sizes, "polygon_sizes", {{"#polygons", -1}});
  const std::vector<int> corners = index_vector(corner_vertices, "corner_vertices");
  const std::vector<int> sizes = index_vector(polygon_sizes, "polygon_sizes");
  // The core's writer trusts its polygons (it would read past the corners); the topology checks them
  // with the same rules and messages as everywhere else.
  MeshTopology::from_polygons(static_cast<int>(points.map.rows()), corners, sizes);
  write_obj(path.string(), points.map, corners, sizes);
}

}  // namespace

void bind_mesh_io(py::module_& module) {
  module.def("read_mesh", &read_mesh_arrays, py::arg("path"),
             "Reads an .obj, .off or .ply (ASCII or binary, either byte order) file, keeping vertex and polygon "
             "order. Returns (positions (#V, 3) float64, corner_vertices int32, polygon_sizes int32), ready for "
             "MeshTopology.from_polygons(). Raises FileNotFoundError for a missing file, ValueError naming the file "
             "and the line or element for a file that cannot be opened, an unknown extension, a malformed or truncated entry, a NaN or infinite coordinate, "
             "a face of fewer than 3 corners or a corner outside the vertices (OBJ corners start at 1).");
  module.def("write_obj", &write_obj_arrays, py::arg("path"), py::arg("positions"), py::arg("corner_vertices"),
             py::arg("polygon_sizes"),
             "Writes (#V, 3) positions and polygons (as for MeshTopology.from_polygons(), which checks them) as a "
             "Wavefront OBJ file. Raises ValueError on bad polygons, RuntimeError if the file cannot be written.");
}

}  // namespace shape_manifold::bindings
