// Fuzz target of the topology builder: a vertex count and polygons (sizes and corners, out-of-range
// and repeated indices included) from the bytes. MeshTopology::from_polygons() must build or refuse
// with std::invalid_argument; what it builds must be self-consistent.

#include "fuzz_input.h"
#include "shape_manifold/mesh_topology.h"

#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace {

void require(bool condition) {
  if (!condition) std::abort();
}

// Whether triangle t has a side running from vertex a to vertex b.
bool traverses(const shape_manifold::MeshTopology& topology, int t, int a, int b) {
  for (int k = 0; k < 3; ++k) {
    if (topology.triangles()(t, k) == a && topology.triangles()(t, (k + 1) % 3) == b) return true;
  }
  return false;
}

// Every index in range, every triangle side on its edge, every interior edge's triangles traversing it
// in opposite directions, pieces numbered densely.
void check(const shape_manifold::MeshTopology& topology) {
  const int V = topology.vertex_count(), T = topology.triangle_count(), E = topology.edge_count();
  const auto& triangles = topology.triangles();
  const auto& edges = topology.edges();
  for (int t = 0; t < T; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = triangles(t, k), b = triangles(t, (k + 1) % 3), e = topology.triangle_edges()(t, k);
      require(a >= 0 && a < V && a != b && e >= 0 && e < E);
      require((edges(e, 0) == a && edges(e, 1) == b) || (edges(e, 0) == b && edges(e, 1) == a));
    }
  }
  for (int e : topology.interior_edges()) {
    const int forwards = topology.edge_triangles()(e, 0), backwards = topology.edge_triangles()(e, 1);
    require(forwards >= 0 && forwards < T && backwards >= 0 && backwards < T);
    require(traverses(topology, forwards, edges(e, 0), edges(e, 1)) && traverses(topology, backwards, edges(e, 1), edges(e, 0)));
  }
  for (int piece : topology.vertex_piece()) require(piece >= -1 && piece < topology.report().piece_count);
  require(topology.report().triangle_count == T && topology.report().edge_count == E);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  shape_manifold::fuzz::FuzzInput input(data, size);
  const int vertex_count = input.integer(-1, 40);
  const int polygon_count = input.integer(0, 40);
  std::vector<int> corners, sizes;
  for (int p = 0; p < polygon_count && !input.empty(); ++p) {
    const int corner_count = input.integer(0, 8);
    sizes.push_back(corner_count == 8 ? input.integer(-4, 3) : corner_count);  // now and then a bad size
    for (int c = 0; c < corner_count; ++c) corners.push_back(input.integer(-2, vertex_count + 1));
  }
  try {
    check(shape_manifold::MeshTopology::from_polygons(vertex_count, corners, sizes));
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
