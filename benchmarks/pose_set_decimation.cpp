#include "pose_set_decimation.h"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Midpoint_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace shape_manifold::benchmarks {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace collapse = CGAL::Surface_mesh_simplification;

Mesh first_pose_mesh(const PoseSet& set) {
  Mesh mesh;
  std::vector<Mesh::Vertex_index> vertices;
  for (int v = 0; v < set.vertex_count(); ++v) {
    vertices.push_back(mesh.add_vertex({set.poses(0, 3 * v), set.poses(0, 3 * v + 1), set.poses(0, 3 * v + 2)}));
  }
  for (std::size_t f = 0; f < set.polygon_sizes.size(); ++f) {
    if (set.polygon_sizes[f] != 3) throw std::invalid_argument("decimate_pose_set needs a triangle mesh");
    const int* c = set.corner_vertices.data() + 3 * f;
    if (mesh.add_face(vertices[c[0]], vertices[c[1]], vertices[c[2]]) == Mesh::null_face()) {
      throw std::invalid_argument("decimate_pose_set needs a manifold mesh (triangle " + std::to_string(f) + ")");
    }
  }
  return mesh;
}

}  // namespace

PoseSet decimate_pose_set(const PoseSet& set, int vertices) {
  if (vertices < 4 || vertices > set.vertex_count()) {
    throw std::invalid_argument("decimate_pose_set: " + std::to_string(vertices) + " vertices asked of a mesh of " +
                                std::to_string(set.vertex_count()));
  }
  Mesh mesh = first_pose_mesh(set);
  // Euler: a closed mesh has about 3 edges per vertex; stopping on the edge count keeps that ratio.
  const std::size_t edges = mesh.number_of_edges() * static_cast<std::size_t>(vertices) / static_cast<std::size_t>(set.vertex_count());
  collapse::Count_stop_predicate<Mesh> stop(edges);
  collapse::edge_collapse(mesh, stop, CGAL::parameters::get_cost(collapse::Edge_length_cost<Mesh>())
                                          .get_placement(collapse::Midpoint_placement<Mesh>()));
  std::vector<int> kept, index_of(static_cast<std::size_t>(set.vertex_count()), -1);
  for (Mesh::Vertex_index v : mesh.vertices()) {
    index_of[v.idx()] = static_cast<int>(kept.size());
    kept.push_back(static_cast<int>(v.idx()));
  }
  PoseSet coarse;
  coarse.name = set.name + "-decimated";
  coarse.files = set.files;
  for (Mesh::Face_index f : mesh.faces()) {
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) coarse.corner_vertices.push_back(index_of[v.idx()]);
    coarse.polygon_sizes.push_back(3);
  }
  coarse.poses.resize(set.poses.rows(), 3 * static_cast<Eigen::Index>(kept.size()));
  for (std::size_t k = 0; k < kept.size(); ++k) {
    coarse.poses.middleCols<3>(3 * static_cast<Eigen::Index>(k)) = set.poses.middleCols<3>(3 * static_cast<Eigen::Index>(kept[k]));
  }
  return coarse;
}

}  // namespace shape_manifold::benchmarks
