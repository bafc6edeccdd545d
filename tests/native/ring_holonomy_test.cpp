#include "core/ring_holonomy.h"

#include "test_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

namespace shape_manifold::test {
namespace {

using detail::take_fold_free_arcs_where_rings_agree;
using detail::ring_walk_w;
using detail::vertex_rings;
using detail::VertexRings;

constexpr double kTwoPi = 2.0 * M_PI;

// Vertices whose every edge is interior and whose triangles form one fan: their link (the far side of each
// triangle round the vertex) is one connected cycle. Counted from the triangle list, independently of the
// ring walk.
std::set<int> surrounded_vertices(const MeshTopology& topology) {
  const int V = topology.vertex_count();
  std::vector<char> open(V, 0);
  for (int e = 0; e < topology.edge_count(); ++e) {
    if (topology.edge_kinds()[e] == EdgeKind::Interior) continue;
    open[topology.edges()(e, 0)] = open[topology.edges()(e, 1)] = 1;
  }
  std::vector<std::vector<std::pair<int, int>>> link(V);
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      link[topology.triangles()(t, k)].emplace_back(topology.triangles()(t, (k + 1) % 3), topology.triangles()(t, (k + 2) % 3));
    }
  }
  std::set<int> surrounded;
  for (int v = 0; v < V; ++v) {
    if (open[v] || link[v].size() < 3) continue;
    std::set<int> reached{link[v][0].first};
    for (bool grew = true; grew;) {
      grew = false;
      for (const auto& [p, q] : link[v]) {
        if (reached.count(p) != reached.count(q)) reached.insert({p, q}), grew = true;
      }
    }
    if (reached.size() == link[v].size()) surrounded.insert(v);
  }
  return surrounded;
}

std::vector<Points> three_poses(const TestMesh& mesh, std::mt19937& random) {
  const double step = mean_edge_length(mesh.topology(), mesh.positions);
  return {mesh.positions, jittered(mesh.positions, 0.05 * step, random), jittered(mesh.positions, 0.05 * step, random)};
}

// Up to `count` interior edges between ringed vertices that share no vertex with each other.
std::vector<int> separate_interior_edges(const MeshTopology& topology, int count) {
  const VertexRings rings = vertex_rings(topology);
  const std::set<int> ringed(rings.vertex.begin(), rings.vertex.end());
  std::vector<int> chosen;
  std::set<int> used;
  const auto& interior = topology.interior_edges();
  for (std::size_t i = 0; i < interior.size() && static_cast<int>(chosen.size()) < count; i += 7) {
    const int e = interior[i], a = topology.edges()(e, 0), b = topology.edges()(e, 1);
    if (used.count(a) || used.count(b) || !ringed.count(a) || !ringed.count(b)) continue;
    chosen.push_back(e);
    used.insert({a, b});
  }
  return chosen;
}

// Ring signs (w > 0) of every row.
std::vector<std::vector<bool>> ring_signs(const VertexRings& rings, const RowMatrix& features) {
  std::vector<std::vector<bool>> signs;
  for (Eigen::Index p = 0; p < features.rows(); ++p) {
    const Eigen::VectorXd w = ring_walk_w(rings, features.row(p).transpose());
    signs.emplace_back();
    for (int k = 0; k < rings.count(); ++k) signs.back().push_back(w[k] > 0.0);
  }
  return signs;
}

class RingHolonomyTest : public ::testing::TestWithParam<MeshFamily> {};

TEST_P(RingHolonomyTest, RingsSurroundExactlyTheVerticesAClosedFanSurrounds) {
  const MeshTopology topology = GetParam().mesh.topology();
  const VertexRings rings = vertex_rings(topology);
  EXPECT_EQ(std::set<int>(rings.vertex.begin(), rings.vertex.end()), surrounded_vertices(topology));
  for (int k = 0; k < rings.count(); ++k) {
    const int v = rings.vertex[k];
    for (int i = rings.offsets[k]; i < rings.offsets[k + 1]; ++i) {
      const int s = rings.spoke[i];
      EXPECT_TRUE(topology.edges()(s, 0) == v || topology.edges()(s, 1) == v) << "ring of " << v << ", spoke " << s;
    }
  }
}

TEST(RingHolonomy, AVertexTwoFansShareHasNoRing) {
  // Two spheres touching at one vertex: every edge there is interior, but its triangles form two fans.
  const TestMesh sphere = icosphere(1);
  TestMesh pinched = combined(sphere, sphere);
  const int shared = 0, twin = sphere.vertex_count();
  for (int& corner : pinched.corners) corner = corner == twin ? shared : corner;
  const MeshTopology topology = pinched.topology();
  const VertexRings rings = vertex_rings(topology);
  EXPECT_EQ(std::set<int>(rings.vertex.begin(), rings.vertex.end()), surrounded_vertices(topology));
  EXPECT_EQ(std::count(rings.vertex.begin(), rings.vertex.end(), shared), 0);
  EXPECT_EQ(rings.count(), 2 * sphere.vertex_count() - 2) << "every other vertex has its ring (the twin is on no face)";
}

TEST_P(RingHolonomyTest, TheWalkRoundEveryRingOfAPoseCloses) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const VertexRings rings = vertex_rings(topology);
  std::mt19937 random(3);
  for (const Points& pose : three_poses(mesh, random)) {
    const Eigen::VectorXd w = ring_walk_w(rings, mesh_features(topology, pose));
    for (int k = 0; k < rings.count(); ++k) EXPECT_NEAR(std::abs(w[k]), 1.0, 1e-13) << "ring of " << rings.vertex[k];
  }
}

TEST_P(RingHolonomyTest, TwoPiMoreOnOneAngleFlipsTheRingsAtItsEndsAlone) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const VertexRings rings = vertex_rings(topology);
  const Eigen::VectorXd features = mesh_features(topology, mesh.positions);
  const Eigen::VectorXd before = ring_walk_w(rings, features);
  for (int e : separate_interior_edges(topology, 3)) {
    Eigen::VectorXd slipped = features;
    slipped[e] += kTwoPi;
    const Eigen::VectorXd after = ring_walk_w(rings, slipped);
    for (int k = 0; k < rings.count(); ++k) {
      const int v = rings.vertex[k];
      const bool end = v == topology.edges()(e, 0) || v == topology.edges()(e, 1);
      EXPECT_NEAR(after[k], end ? -before[k] : before[k], 1e-12) << "edge " << e << ", ring of " << v;
    }
  }
}

// `features` with pose 1's angle 2 pi less on `edges`, as an unwrapping that took the way through +-pi
// would leave them.
void slip(RowMatrix& features, const std::vector<int>& edges) {
  for (int e : edges) features(1, e) -= kTwoPi;
}

TEST_P(RingHolonomyTest, FoldFreeArcsAreTakenWhereTheyBringTheRingsIntoAgreement) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const VertexRings rings = vertex_rings(topology);
  std::mt19937 random(5);
  const RowMatrix unwrapped = pose_features(topology, stack_poses(three_poses(mesh, random)));
  const std::vector<int> slips = separate_interior_edges(topology, 3);
  if (slips.empty()) GTEST_SKIP() << "no interior edge between closed rings";
  RowMatrix features = unwrapped;
  slip(features, slips);
  EXPECT_NE(ring_signs(rings, features)[1], ring_signs(rings, features)[0]) << "the slips must show in the rings";

  EXPECT_EQ(take_fold_free_arcs_where_rings_agree(topology, features), static_cast<int>(slips.size()));
  const std::vector<std::vector<bool>> signs = ring_signs(rings, features);
  EXPECT_EQ(signs[1], signs[0]);
  EXPECT_EQ(signs[2], signs[0]);
  EXPECT_LT((features - unwrapped).cwiseAbs().maxCoeff(), 1e-12) << "every slipped column back, nothing else moved";
}

TEST_P(RingHolonomyTest, FoldsPastPiThatKeepTheRingsInAgreementStay) {
  // A whole column past +-pi walks its rings the other way in every pose alike, and two slips at one vertex
  // leave it walked alike: neither alone would bring all its rings into agreement.
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(6);
  RowMatrix features = pose_features(topology, stack_poses(three_poses(mesh, random)));
  const std::vector<int> whole = separate_interior_edges(topology, 2);
  if (whole.empty()) GTEST_SKIP() << "no interior edge between closed rings";
  for (int e : whole) features.col(e).array() += kTwoPi;
  std::vector<int> meeting;  // two interior edges that share a ringed vertex
  const VertexRings rings = vertex_rings(topology);
  for (int k = 0; k < rings.count() && meeting.empty(); ++k) {
    const int a = rings.spoke[rings.offsets[k]], b = rings.spoke[rings.offsets[k] + 1];
    if (std::find(whole.begin(), whole.end(), a) == whole.end() && std::find(whole.begin(), whole.end(), b) == whole.end()) {
      meeting = {a, b};
    }
  }
  slip(features, meeting);
  const RowMatrix before = features;
  EXPECT_EQ(take_fold_free_arcs_where_rings_agree(topology, features), 0);
  EXPECT_EQ((features - before).cwiseAbs().maxCoeff(), 0.0);
}

TEST_P(RingHolonomyTest, BlendsOfPosesWhoseRingWalksAgreePassNoHalfTurn) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const VertexRings rings = vertex_rings(topology);
  const std::vector<int> slips = separate_interior_edges(topology, 3);
  if (slips.empty()) GTEST_SKIP() << "no interior edge between closed rings";
  std::mt19937 random(7);
  RowMatrix features = pose_features(topology, stack_poses(three_poses(mesh, random)));
  slip(features, slips);
  const auto least_w = [&](double t) {
    return ring_walk_w(rings, ((1 - t) * features.row(0) + t * features.row(1)).transpose()).cwiseAbs().minCoeff();
  };
  double least_slipped = 1.0;
  for (double t = 0.0; t <= 1.0; t += 1.0 / 64) least_slipped = std::min(least_slipped, least_w(t));
  EXPECT_LT(least_slipped, 0.05) << "a slipped ring passes a half turn (w = 0) between the poses";
  take_fold_free_arcs_where_rings_agree(topology, features);
  for (double t = 0.0; t <= 1.0; t += 1.0 / 64) EXPECT_GT(least_w(t), 0.9) << "t = " << t;
}

// Pairs of consecutive poses and rings whose walks differ between the two.
int differing_walks(const VertexRings& rings, const RowMatrix& features) {
  const std::vector<std::vector<bool>> signs = ring_signs(rings, features);
  int count = 0;
  for (std::size_t p = 0; p + 1 < signs.size(); ++p) {
    for (int k = 0; k < rings.count(); ++k) count += signs[p][k] != signs[p + 1][k];
  }
  return count;
}

// For each interior edge the other interior edges of its triangles (pose_features' neighbours).
std::vector<std::vector<int>> triangle_neighbours(const MeshTopology& topology) {
  std::vector<std::vector<int>> neighbours(topology.edge_count());
  for (int e : topology.interior_edges()) {
    for (int side = 0; side < 2; ++side) {
      for (int k = 0; k < 3; ++k) {
        const int d = topology.triangle_edges()(topology.edge_triangles()(e, side), k);
        if (d != e && topology.edge_kinds()[d] == EdgeKind::Interior &&
            std::find(neighbours[e].begin(), neighbours[e].end(), d) == neighbours[e].end()) {
          neighbours[e].push_back(d);
        }
      }
    }
  }
  return neighbours;
}

// The open grid with the apex of one triangle of a middle edge turned about that edge by `angle` (a fold of
// that one edge, the triangle folded over its neighbour as `angle` nears +-pi), every vertex then jittered.
Points folded_grid(const TestMesh& grid, const MeshTopology& topology, int edge, double angle, std::mt19937& random) {
  Points x = grid.positions;
  const int a = topology.edges()(edge, 0), b = topology.edges()(edge, 1);
  const int t = topology.edge_triangles()(edge, 0);
  int apex = -1;
  for (int k = 0; k < 3; ++k) {
    const int v = topology.triangles()(t, k);
    if (v != a && v != b) apex = v;
  }
  const Eigen::Vector3d axis = (x.row(b) - x.row(a)).normalized().transpose();
  const Eigen::Vector3d from = (x.row(apex) - x.row(a)).transpose();
  x.row(apex) = (x.row(a).transpose() + Eigen::AngleAxisd(angle, axis) * from).transpose();
  return jittered(x, 0.02, random);
}

TEST(RingHolonomy, PoseFeaturesKeepsAFoldOfOneEdgeWithinPlusMinusPiWhereTheRingsAgreeThere) {
  // One edge folded nearly shut one way in one pose and the other way in another: through +-pi the way is
  // shorter, and the unwrapping by neighbours takes it, but then the rings at the edge's ends close one
  // way in some poses and the other way in others; within [-pi, pi] every pose closes them alike.
  const TestMesh grid = open_grid(6, 6);
  const MeshTopology topology = grid.topology();
  const VertexRings rings = vertex_rings(topology);
  const int middle = 3 * 7 + 3, edge = [&] {
    for (int e : topology.interior_edges()) {
      if (topology.edges()(e, 0) == middle || topology.edges()(e, 1) == middle) return e;
    }
    return -1;
  }();
  ASSERT_GE(edge, 0);
  std::mt19937 random(11);
  const std::vector<Points> poses{folded_grid(grid, topology, edge, 0.0, random), folded_grid(grid, topology, edge, 2.9, random),
                                  folded_grid(grid, topology, edge, -2.9, random)};
  const int E = topology.edge_count();
  RowMatrix by_neighbours(3, 2 * E);
  for (int p = 0; p < 3; ++p) by_neighbours.row(p) = mesh_features(topology, poses[p]).transpose();
  unwrap_angles_consistently(by_neighbours.leftCols(E), triangle_neighbours(topology));
  ASSERT_GT(by_neighbours.col(edge).cwiseAbs().maxCoeff(), M_PI) << "the neighbours take the way through +-pi";
  ASSERT_GT(differing_walks(rings, by_neighbours), 0);

  const RowMatrix features = pose_features(topology, stack_poses(poses));
  EXPECT_LE(features.col(edge).cwiseAbs().maxCoeff(), M_PI);
  EXPECT_EQ(differing_walks(rings, features), 0);
}

INSTANTIATE_TEST_SUITE_P(Families, RingHolonomyTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

TEST(RingHolonomy, ARealSetTakesFoldFreeArcsWhereTheRingsThenAgree) {
  if (!dataset_available("lion-poses")) GTEST_SKIP() << "lion-poses not found under " << datasets_root();
  const PoseSet set = load_pose_set("lion-poses");
  const MeshTopology topology = set.topology();
  const VertexRings rings = vertex_rings(topology);
  ASSERT_EQ(rings.count(), topology.vertex_count()) << "the lion is closed";
  const int E = topology.edge_count();
  const RowMatrix features = pose_features(topology, stack_poses(set.poses));
  RowMatrix by_neighbours(features.rows(), 2 * E);
  for (std::size_t p = 0; p < set.poses.size(); ++p) by_neighbours.row(p) = mesh_features(topology, set.poses[p]).transpose();
  unwrap_angles_consistently(by_neighbours.leftCols(E), triangle_neighbours(topology));

  const int now = differing_walks(rings, features), before = differing_walks(rings, by_neighbours);
  EXPECT_LT(now, before);
  RecordProperty("differing_walks", now);
  RecordProperty("differing_walks_by_neighbours", before);
  int changed = 0;
  for (int e = 0; e < E; ++e) {
    const Eigen::ArrayXd shift = (features.col(e) - by_neighbours.col(e)).array();
    if ((shift - shift[0]).abs().maxCoeff() < 1e-9) continue;  // the same arc
    ++changed;
    EXPECT_LE(features.col(e).cwiseAbs().maxCoeff(), M_PI) << "edge " << e << " changed to an arc that passes +-pi";
  }
  EXPECT_GT(changed, 0);
  RowMatrix again = features;
  EXPECT_EQ(take_fold_free_arcs_where_rings_agree(topology, again), 0) << "pose_features leaves nothing to take";
}

}  // namespace
}  // namespace shape_manifold::test
