#include "shape_manifold/mesh_topology.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>

namespace shape_manifold::test {
namespace {

using EdgeKey = std::pair<int, int>;

EdgeKey undirected(int a, int b) { return std::minmax(a, b); }

// How many triangles use each undirected edge, counted without the core (std::map keeps keys sorted).
std::map<EdgeKey, int> triangles_per_edge(const Triangles& triangles) {
  std::map<EdgeKey, int> uses;
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    for (int k = 0; k < 3; ++k) ++uses[undirected(triangles(t, k), triangles(t, (k + 1) % 3))];
  }
  return uses;
}

// Whether triangle t runs from a to b along one of its sides.
bool traverses(const Triangles& triangles, int t, int a, int b) {
  for (int k = 0; k < 3; ++k) {
    if (triangles(t, k) == a && triangles(t, (k + 1) % 3) == b) return true;
  }
  return false;
}

// Connected components of the vertices through shared triangles, by flood fill; -1 for unused vertices.
std::vector<int> vertex_components(int vertex_count, const Triangles& triangles) {
  std::vector<std::vector<int>> neighbours(vertex_count);
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    for (int k = 0; k < 3; ++k) neighbours[triangles(t, k)].push_back(triangles(t, (k + 1) % 3));
    for (int k = 0; k < 3; ++k) neighbours[triangles(t, (k + 1) % 3)].push_back(triangles(t, k));
  }
  std::vector<int> component(vertex_count, -1);
  int count = 0;
  for (int seed = 0; seed < vertex_count; ++seed) {
    if (component[seed] >= 0 || neighbours[seed].empty()) continue;
    std::vector<int> stack{seed};
    component[seed] = count;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int u : neighbours[v]) {
        if (component[u] < 0) stack.push_back(u), component[u] = count;
      }
    }
    ++count;
  }
  return component;
}

std::vector<int> polygon_corners(const TestMesh& mesh, int polygon) {
  const int offset = std::accumulate(mesh.sizes.begin(), mesh.sizes.begin() + polygon, 0);
  return {mesh.corners.begin() + offset, mesh.corners.begin() + offset + mesh.sizes[polygon]};
}

class TopologyFamilyTest : public ::testing::TestWithParam<MeshFamily> {};

TEST_P(TopologyFamilyTest, EdgesAreTheDistinctTriangleSidesInSortedOrder) {
  const MeshTopology topology = GetParam().mesh.topology();
  const auto uses = triangles_per_edge(topology.triangles());
  ASSERT_EQ(topology.edge_count(), static_cast<int>(uses.size()));
  int e = 0;
  for (const auto& [key, count] : uses) {
    EXPECT_EQ(undirected(topology.edges()(e, 0), topology.edges()(e, 1)), key) << "edge " << e;
    ++e;
  }
}

TEST_P(TopologyFamilyTest, EdgeKindsAndCountsFollowTheTrianglesOnEachEdge) {
  const MeshTopology topology = GetParam().mesh.topology();
  const auto uses = triangles_per_edge(topology.triangles());
  int boundary = 0, non_manifold = 0, e = 0;
  std::vector<int> interior;
  for (const auto& entry : uses) {
    const int count = entry.second;
    const EdgeKind kind = topology.edge_kinds()[e];
    if (count == 1) {
      EXPECT_EQ(kind, EdgeKind::Boundary) << "edge " << e;
    } else if (count == 2) {
      EXPECT_TRUE(kind == EdgeKind::Interior || kind == EdgeKind::Seam) << "edge " << e;
    } else {
      EXPECT_EQ(kind, EdgeKind::NonManifold) << "edge " << e;
    }
    boundary += count == 1;
    non_manifold += count >= 3;
    if (kind == EdgeKind::Interior) interior.push_back(e);
    ++e;
  }
  const TopologyReport& report = topology.report();
  EXPECT_EQ(report.edge_count, topology.edge_count());
  EXPECT_EQ(report.boundary_edge_count, boundary);
  EXPECT_EQ(report.non_manifold_edge_count, non_manifold);
  EXPECT_EQ(report.seam_edge_count, 0) << "every family is orientable";
  EXPECT_EQ(topology.interior_edges(), interior);
}

TEST_P(TopologyFamilyTest, TriangleSidesNameTheEdgesJoiningTheirCorners) {
  const MeshTopology topology = GetParam().mesh.topology();
  const Triangles& triangles = topology.triangles();
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int e = topology.triangle_edges()(t, k);
      EXPECT_EQ(undirected(topology.edges()(e, 0), topology.edges()(e, 1)),
                undirected(triangles(t, k), triangles(t, (k + 1) % 3)))
          << "triangle " << t << " side " << k;
    }
  }
}

TEST_P(TopologyFamilyTest, EdgesAreDirectedByTheirFirstTriangleAndInteriorEdgesAreConsistent) {
  const MeshTopology topology = GetParam().mesh.topology();
  const Triangles& triangles = topology.triangles();
  for (int e = 0; e < topology.edge_count(); ++e) {
    const int a = topology.edges()(e, 0), b = topology.edges()(e, 1);
    const int first = topology.edge_triangles()(e, 0), second = topology.edge_triangles()(e, 1);
    EXPECT_TRUE(traverses(triangles, first, a, b)) << "edge " << e;
    if (topology.edge_kinds()[e] == EdgeKind::Interior) {
      EXPECT_TRUE(traverses(triangles, second, b, a)) << "interior edge " << e << " is not traversed backwards";
    } else {
      EXPECT_EQ(second, -1) << "edge " << e;
    }
  }
}

TEST_P(TopologyFamilyTest, PolygonsAreFanTriangulatedFromTheirFirstCorner) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const int expected = std::accumulate(mesh.sizes.begin(), mesh.sizes.end(), 0) - 2 * static_cast<int>(mesh.sizes.size());
  ASSERT_EQ(topology.triangle_count(), expected);
  ASSERT_EQ(topology.triangle_polygon().size(), static_cast<std::size_t>(expected));
  std::vector<int> per_polygon(mesh.sizes.size(), 0);
  for (int t = 0; t < topology.triangle_count(); ++t) {
    const int p = topology.triangle_polygon()[t];
    ASSERT_GE(p, 0);
    ASSERT_LT(p, static_cast<int>(mesh.sizes.size()));
    const std::vector<int> corners = polygon_corners(mesh, p);
    // Fan triangle k of a polygon holds corners 0, k + 1 and k + 2 (in either winding).
    const int k = per_polygon[p]++;
    const std::set<int> fan{corners[0], corners[k + 1], corners[k + 2]};
    const std::set<int> actual{topology.triangles()(t, 0), topology.triangles()(t, 1), topology.triangles()(t, 2)};
    EXPECT_EQ(actual, fan) << "triangle " << t << " of polygon " << p;
  }
  for (std::size_t p = 0; p < mesh.sizes.size(); ++p) EXPECT_EQ(per_polygon[p], mesh.sizes[p] - 2) << "polygon " << p;
}

TEST_P(TopologyFamilyTest, PiecesAreTheConnectedComponentsOfTheTriangles) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const std::vector<int> component = vertex_components(mesh.vertex_count(), topology.triangles());
  const auto& piece = topology.vertex_piece();
  std::map<int, int> piece_of_component;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    ASSERT_EQ(piece[v] < 0, component[v] < 0) << "vertex " << v;
    if (component[v] < 0) continue;
    ASSERT_LT(piece[v], topology.report().piece_count);
    const auto inserted = piece_of_component.emplace(component[v], piece[v]);
    EXPECT_EQ(inserted.first->second, piece[v]) << "vertex " << v << " split from its component";
  }
  std::set<int> pieces;
  for (const auto& entry : piece_of_component) pieces.insert(entry.second);
  EXPECT_EQ(pieces.size(), piece_of_component.size()) << "two components share a piece number";
  EXPECT_EQ(topology.report().piece_count, static_cast<int>(pieces.size()));
  EXPECT_EQ(topology.report().loose_vertex_count, static_cast<int>(std::count(component.begin(), component.end(), -1)));
}

INSTANTIATE_TEST_SUITE_P(Families, TopologyFamilyTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

TEST(MeshTopology, ClosedSpheresSatisfyEulerCharacteristicTwo) {
  for (int subdivisions = 0; subdivisions <= 3; ++subdivisions) {
    const MeshTopology topology = icosphere(subdivisions).topology();
    const int V = topology.vertex_count(), E = topology.edge_count(), F = topology.triangle_count();
    EXPECT_EQ(V - E + F, 2) << "subdivisions " << subdivisions;
    EXPECT_EQ(2 * E, 3 * F) << "every edge of a closed triangle mesh has two triangles";
    EXPECT_EQ(topology.report().boundary_edge_count, 0);
    EXPECT_EQ(static_cast<int>(topology.interior_edges().size()), E);
  }
}

TEST(MeshTopology, GridHasItsPerimeterAsBoundary) {
  for (const auto& [nx, ny] : std::vector<std::pair<int, int>>{{1, 1}, {3, 2}, {6, 5}}) {
    for (const TestMesh& mesh : {open_grid(nx, ny), quad_grid(nx, ny)}) {
      const MeshTopology topology = mesh.topology();
      const int sides = nx * (ny + 1) + ny * (nx + 1), diagonals = nx * ny;
      EXPECT_EQ(topology.edge_count(), sides + diagonals) << nx << " x " << ny;
      EXPECT_EQ(topology.report().boundary_edge_count, 2 * (nx + ny)) << nx << " x " << ny;
      EXPECT_EQ(topology.vertex_count() - topology.edge_count() + topology.triangle_count(), 1) << "a disc";
    }
  }
}

TEST(MeshTopology, FinMakesExactlyOneNonManifoldEdge) {
  const MeshTopology topology = non_manifold_fin().topology();
  EXPECT_EQ(topology.report().non_manifold_edge_count, 1);
  const auto kinds = topology.edge_kinds();
  const int e = static_cast<int>(std::find(kinds.begin(), kinds.end(), EdgeKind::NonManifold) - kinds.begin());
  ASSERT_LT(e, topology.edge_count());
  EXPECT_EQ(undirected(topology.edges()(e, 0), topology.edges()(e, 1)), undirected(6, 12)) << "the fin's base";
}

TEST(MeshTopology, LooseVertexIsCountedAndBelongsToNoPiece) {
  const int loose = 20;
  const MeshTopology topology = with_loose_vertex(icosphere(1), loose).topology();
  EXPECT_EQ(topology.report().loose_vertex_count, 1);
  EXPECT_EQ(topology.vertex_piece()[loose], -1);
  EXPECT_EQ(topology.report().piece_count, 1);
}

TEST(MeshTopology, SeparatePiecesAreNumberedApart) {
  const TestMesh sphere = icosphere(1);
  const MeshTopology topology = two_pieces().topology();
  ASSERT_EQ(topology.report().piece_count, 2);
  const auto& piece = topology.vertex_piece();
  for (int v = 0; v < topology.vertex_count(); ++v) {
    EXPECT_EQ(piece[v], piece[v < sphere.vertex_count() ? 0 : topology.vertex_count() - 1]) << "vertex " << v;
  }
  EXPECT_NE(piece.front(), piece.back());
}

// The triangles of a mesh as cyclic vertex sequences, so that equal windings compare equal.
std::set<std::array<int, 3>> canonical_windings(const Triangles& triangles) {
  std::set<std::array<int, 3>> windings;
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    std::array<int, 3> w{triangles(t, 0), triangles(t, 1), triangles(t, 2)};
    std::rotate(w.begin(), std::min_element(w.begin(), w.end()), w.end());
    windings.insert(w);
  }
  return windings;
}

TEST(MeshTopology, FlippedInputFacesAreTurnedBackToAgreeWithFaceZero) {
  const TestMesh sphere = icosphere(2);
  int reversed = 0;
  const MeshTopology topology = with_flipped_faces(sphere, 3, &reversed).topology();
  ASSERT_GT(reversed, 0);
  EXPECT_EQ(topology.report().reoriented_triangle_count, reversed);
  EXPECT_EQ(canonical_windings(topology.triangles()), canonical_windings(sphere.topology().triangles()));
  EXPECT_EQ(static_cast<int>(topology.interior_edges().size()), topology.edge_count());
}

TEST(MeshTopology, MoebiusBandClosesWithOneSeam) {
  // A strip of cells whose far end is glued to its near end with the sides swapped: non-orientable.
  const int cells = 8, top = cells + 1;  // vertex (i, 0) is i, vertex (i, 1) is top + i
  const TestMesh strip = open_grid(cells, 1);
  std::vector<int> corners = strip.corners;
  for (int& v : corners) {
    if (v == cells) v = top;             // bottom end -> top start
    else if (v == top + cells) v = 0;    // top end -> bottom start
  }
  const MeshTopology topology = MeshTopology::from_polygons(strip.vertex_count(), corners, strip.sizes);
  EXPECT_EQ(topology.report().seam_edge_count, 1);
  EXPECT_EQ(std::count(topology.edge_kinds().begin(), topology.edge_kinds().end(), EdgeKind::Seam), 1);
}

TEST(MeshTopology, FromTrianglesMatchesFromPolygons) {
  const TestMesh sphere = icosphere(1);
  const Triangles triangles = Eigen::Map<const Triangles>(sphere.corners.data(), sphere.sizes.size(), 3);
  const MeshTopology a = MeshTopology::from_triangles(sphere.vertex_count(), triangles);
  const MeshTopology b = sphere.topology();
  EXPECT_TRUE(a.triangles() == b.triangles());
  EXPECT_TRUE(a.edges() == b.edges());
  EXPECT_TRUE(a.edge_triangles() == b.edge_triangles());
}

struct BadPolygons {
  std::string name;
  int vertex_count;
  std::vector<int> corners;
  std::vector<int> sizes;
};

class TopologyRejectsTest : public ::testing::TestWithParam<BadPolygons> {};

TEST_P(TopologyRejectsTest, ThrowsInvalidArgument) {
  const BadPolygons& bad = GetParam();
  EXPECT_THROW(MeshTopology::from_polygons(bad.vertex_count, bad.corners, bad.sizes), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(
    BadInput, TopologyRejectsTest,
    ::testing::Values(BadPolygons{"index_past_end", 3, {0, 1, 3}, {3}},
                      BadPolygons{"negative_index", 3, {0, 1, -1}, {3}},
                      BadPolygons{"two_corners", 3, {0, 1}, {2}},
                      BadPolygons{"sizes_short_of_corners", 4, {0, 1, 2, 3}, {3}},
                      BadPolygons{"sizes_past_corners", 3, {0, 1, 2}, {4}},
                      BadPolygons{"repeated_vertex", 4, {0, 1, 1, 2}, {4}},
                      BadPolygons{"no_vertices", 0, {}, {}},
                      BadPolygons{"negative_vertex_count", -1, {0, 1, 2}, {3}}),
    param_name<BadPolygons>);

}  // namespace
}  // namespace shape_manifold::test
