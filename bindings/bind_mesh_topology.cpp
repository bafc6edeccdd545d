/// @file bind_mesh_topology.cpp
/// MeshTopology, EdgeKind and TopologyReport. Connectivity arrays are returned as read-only views into
/// the topology (which never changes after construction), so reading them costs no copy.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/mesh_topology.h"

#include <string>

namespace shape_manifold::bindings {
namespace {

const MeshTopology& topology_of(const py::object& self) { return self.cast<const MeshTopology&>(); }

MeshTopology topology_from_polygons(int vertex_count, const ArrayLike& corner_vertices, const ArrayLike& polygon_sizes) {
  require_shape(corner_vertices, "corner_vertices", {{"#corners", -1}});
  require_shape(polygon_sizes, "polygon_sizes", {{"#polygons", -1}});
  return MeshTopology::from_polygons(vertex_count, index_vector(corner_vertices, "corner_vertices"),
                                     index_vector(polygon_sizes, "polygon_sizes"));
}

MeshTopology topology_from_triangles(int vertex_count, const ArrayLike& triangles) {
  require_shape(triangles, "triangles", {{"#F", -1}, {"3", 3}});
  const std::vector<int> corners = index_vector(triangles, "triangles");
  return MeshTopology::from_triangles(vertex_count,
                                      Eigen::Map<const Triangles>(corners.data(), triangles.shape(0), 3));
}

/// EdgeKind values as int8, the dtype numpy compares cheaply against int(EdgeKind.X).
py::array edge_kinds_array(const MeshTopology& topology) {
  std::vector<std::int8_t> kinds(topology.edge_kinds().size());
  for (std::size_t e = 0; e < kinds.size(); ++e) kinds[e] = static_cast<std::int8_t>(topology.edge_kinds()[e]);
  const auto count = static_cast<py::ssize_t>(kinds.size());
  return owning_array(std::move(kinds), {count});
}

std::string report_repr(const TopologyReport& r) {
  auto field = [](const char* name, int value) { return std::string(name) + "=" + std::to_string(value); };
  return "TopologyReport(" + field("vertex_count", r.vertex_count) + ", " + field("polygon_count", r.polygon_count) +
         ", " + field("triangle_count", r.triangle_count) + ", " + field("edge_count", r.edge_count) + ", " +
         field("boundary_edge_count", r.boundary_edge_count) + ", " +
         field("non_manifold_edge_count", r.non_manifold_edge_count) + ", " + field("seam_edge_count", r.seam_edge_count) +
         ", " + field("reoriented_triangle_count", r.reoriented_triangle_count) + ", " +
         field("loose_vertex_count", r.loose_vertex_count) + ", " + field("piece_count", r.piece_count) + ")";
}

std::string topology_repr(const MeshTopology& t) {
  return "MeshTopology(vertex_count=" + std::to_string(t.vertex_count()) +
         ", triangle_count=" + std::to_string(t.triangle_count()) + ", edge_count=" + std::to_string(t.edge_count()) +
         ", piece_count=" + std::to_string(t.report().piece_count) + ")";
}

void bind_edge_kind(py::module_& module) {
  py::enum_<EdgeKind>(module, "EdgeKind", "How an edge takes part in bending; int(kind) is its edge_kinds value.")
      .value("Interior", EdgeKind::Interior, "two consistently oriented triangles: a length and a dihedral angle")
      .value("Boundary", EdgeKind::Boundary, "one triangle: length only")
      .value("NonManifold", EdgeKind::NonManifold, "three or more triangles: length only, no bending term")
      .value("Seam", EdgeKind::Seam, "two triangles whose orientations cannot agree: length only");
}

void bind_topology_report(py::module_& module) {
  py::class_<TopologyReport>(module, "TopologyReport", "What the topology found in the input (counts).")
      .def_readonly("vertex_count", &TopologyReport::vertex_count, "#V, including vertices on no face")
      .def_readonly("polygon_count", &TopologyReport::polygon_count, "polygons given")
      .def_readonly("triangle_count", &TopologyReport::triangle_count, "triangles after triangulating the polygons")
      .def_readonly("edge_count", &TopologyReport::edge_count, "#E of the triangulation")
      .def_readonly("boundary_edge_count", &TopologyReport::boundary_edge_count, "edges with one triangle")
      .def_readonly("non_manifold_edge_count", &TopologyReport::non_manifold_edge_count,
                    "edges with three or more triangles (no bending term)")
      .def_readonly("seam_edge_count", &TopologyReport::seam_edge_count,
                    "edges where a non-orientable piece closes (no bending term)")
      .def_readonly("reoriented_triangle_count", &TopologyReport::reoriented_triangle_count,
                    "triangles flipped to agree with their neighbours")
      .def_readonly("loose_vertex_count", &TopologyReport::loose_vertex_count,
                    "vertices on no face (they follow the reference)")
      .def_readonly("piece_count", &TopologyReport::piece_count, "connected pieces")
      .def("__repr__", &report_repr);
}

void bind_topology_class(py::module_& module) {
  py::class_<MeshTopology>(module, "MeshTopology",
                           "Triangulated, consistently oriented connectivity of a polygon mesh, shared by all its "
                           "poses. Build it with from_polygons() or from_triangles(); it never changes afterwards.")
      .def_static("from_polygons", &topology_from_polygons, py::arg("vertex_count"), py::arg("corner_vertices"),
                  py::arg("polygon_sizes"),
                  "Builds from Blender's polygon layout: corner_vertices holds every polygon's corner indices one "
                  "polygon after another, polygon_sizes one corner count per polygon (1-D integer arrays). Polygons "
                  "are fan-triangulated from their first corner. Raises ValueError on a polygon with fewer than 3 "
                  "corners, sizes that do not add up to the corners, an index outside [0, vertex_count) or a "
                  "polygon using a vertex twice.")
      .def_static("from_triangles", &topology_from_triangles, py::arg("vertex_count"), py::arg("triangles"),
                  "Builds from a (#F, 3) integer triangle array (any integer dtype). Same failures as from_polygons().")
      .def_property_readonly("vertex_count", &MeshTopology::vertex_count, "#V, including loose vertices")
      .def_property_readonly("triangle_count", &MeshTopology::triangle_count, "#T")
      .def_property_readonly("edge_count", &MeshTopology::edge_count, "#E")
      .def_property_readonly(
          "triangles",
          [](const py::object& self) {
            const Triangles& t = topology_of(self).triangles();
            return readonly_view(t.data(), {t.rows(), 3}, self);
          },
          "(#T, 3) int32, consistently oriented triangles (read-only view)")
      .def_property_readonly(
          "triangle_polygon",
          [](const py::object& self) {
            const std::vector<int>& p = topology_of(self).triangle_polygon();
            return readonly_view(p.data(), {static_cast<py::ssize_t>(p.size())}, self);
          },
          "(#T,) int32, the polygon each triangle came from (read-only view)")
      .def_property_readonly(
          "edges",
          [](const py::object& self) {
            const EdgeList& e = topology_of(self).edges();
            return readonly_view(e.data(), {e.rows(), 2}, self);
          },
          "(#E, 2) int32 endpoints, directed as the edge's first triangle traverses it (read-only view)")
      .def_property_readonly(
          "edge_kinds", [](const MeshTopology& t) { return edge_kinds_array(t); },
          "(#E,) int8, the EdgeKind of each edge (compare with int(EdgeKind.Interior) etc.; a copy)")
      .def_property_readonly(
          "triangle_edges",
          [](const py::object& self) {
            const Triangles& t = topology_of(self).triangle_edges();
            return readonly_view(t.data(), {t.rows(), 3}, self);
          },
          "(#T, 3) int32 edge of each triangle side; side k joins corners k and (k + 1) % 3 (read-only view)")
      .def_property_readonly(
          "edge_triangles",
          [](const py::object& self) {
            const EdgeList& e = topology_of(self).edge_triangles();
            return readonly_view(e.data(), {e.rows(), 2}, self);
          },
          "(#E, 2) int32 triangles of each edge: column 0 traverses it forwards, column 1 backwards; -1 in "
          "column 1 for boundary, seam and non-manifold edges (read-only view)")
      .def_property_readonly(
          "vertex_piece",
          [](const py::object& self) {
            const std::vector<int>& p = topology_of(self).vertex_piece();
            return readonly_view(p.data(), {static_cast<py::ssize_t>(p.size())}, self);
          },
          "(#V,) int32 connected piece of each vertex, -1 for a loose vertex (read-only view)")
      .def_property_readonly(
          "interior_edges",
          [](const py::object& self) {
            const std::vector<int>& i = topology_of(self).interior_edges();
            return readonly_view(i.data(), {static_cast<py::ssize_t>(i.size())}, self);
          },
          "int32 indices of the Interior edges, increasing (read-only view)")
      .def_property_readonly(
          "report", [](const MeshTopology& t) { return t.report(); }, "TopologyReport: counts of what was found (a copy)")
      .def("__repr__", &topology_repr);
}

}  // namespace

void bind_mesh_topology(py::module_& module) {
  bind_edge_kind(module);
  bind_topology_report(module);
  bind_topology_class(module);
}

}  // namespace shape_manifold::bindings
