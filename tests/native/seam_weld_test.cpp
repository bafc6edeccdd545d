#include "manifold/seam_weld.h"

#include "shape_manifold/keyframe_sequence.h"
#include "shape_manifold/shape_manifold.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <set>
#include <utility>
#include <vector>

namespace shape_manifold::test {
namespace {

// Three poses of a mesh: as it is, and deformed smoothly once and twice.
std::vector<Points> three_poses(const Points& positions) {
  return {positions, wobbled(positions), 1.1 * wobbled(wobbled(positions))};
}

RowMatrix stacked_with_copies(const std::vector<Points>& poses, const std::vector<int>& copied) {
  std::vector<Points> out;
  for (const Points& pose : poses) out.push_back(with_copies(pose, copied));
  return stack_poses(out);
}

// Frames of blends inside and outside the keyframes' hull, then of the keys in order, each route of the
// manifold's.
RowMatrix frames_of(ShapeManifold& manifold) {
  RowMatrix weights(3, 3);
  weights << 0.5, 0.5, 0.0, 0.2, 0.3, 0.5, -0.1, 0.6, 0.5;
  const KeyframeSequence sequence(3, {0, 1, 2}, false);
  const RowMatrix blends = manifold.sample_weights(weights).positions;
  const RowMatrix in_order = manifold.sample_sequence(sequence, {0.25, 0.5, 1.5}).positions;
  const Points preview = manifold.preview_weights(weights.row(1).transpose()).positions;
  RowMatrix frames(blends.rows() + in_order.rows() + 1, blends.cols());
  frames << blends, in_order, Eigen::Map<const Eigen::RowVectorXd>(preview.data(), preview.size());
  return frames;
}

class SeamWeldTest : public ::testing::TestWithParam<MeshFamily> {};

// A mesh cut open (as a glTF import splits it at its UV seams) gives the frames of the whole mesh, each
// copy where its vertex is: the cut stays closed between keys, and the pieces keep the bending across it.
TEST_P(SeamWeldTest, AMeshCutOpenGivesTheFramesOfTheWholeMesh) {
  const TestMesh& mesh = GetParam().mesh;
  std::vector<int> copied;
  const TestMesh cut = split_along(mesh, 1, mesh.positions.col(1).mean(), &copied);
  ASSERT_FALSE(copied.empty());
  const std::vector<Points> poses = three_poses(mesh.positions);
  ShapeManifold whole(mesh.topology(), stack_poses(poses));
  ShapeManifold opened(cut.topology(), stacked_with_copies(poses, copied));
  const RowMatrix expected = frames_of(whole), frames = frames_of(opened);
  const int V = mesh.vertex_count();
  const double scale = (mesh.positions.colwise().maxCoeff() - mesh.positions.colwise().minCoeff()).norm();
  // Where the mesh is manifold and its triangles agree in orientation, the cut closes again; elsewhere the
  // copies are only kept together.
  const TopologyReport report = mesh.topology().report();
  const bool closes = report.non_manifold_edge_count == 0 && report.reoriented_triangle_count == 0;
  EXPECT_EQ(opened.seam_vertex_count(), static_cast<int>(copied.size()));
  if (closes) EXPECT_EQ(opened.welded_topology().vertex_count(), V);
  EXPECT_EQ(opened.topology().vertex_count(), cut.vertex_count());
  EXPECT_EQ(opened.keyframes(), stacked_with_copies(poses, copied));
  for (Eigen::Index f = 0; f < frames.rows(); ++f) {
    const Points frame = unstack_pose(frames, f);
    for (std::size_t k = 0; k < copied.size(); ++k) {
      EXPECT_EQ(frame.row(V + static_cast<Eigen::Index>(k)), frame.row(copied[k])) << "frame " << f << ", copy " << k;
    }
    if (closes) EXPECT_LT(max_vertex_distance(frame.topRows(V), unstack_pose(expected, f)), 1e-9 * scale) << "frame " << f;
  }
  const RowMatrix keys = opened.sample_weights(RowMatrix::Identity(3, 3)).positions;
  for (int j = 0; j < 3; ++j) {
    EXPECT_LT(max_vertex_distance(unstack_pose(keys, j), unstack_pose(opened.keyframes(), j)), 1e-9 * scale) << "key " << j;
  }
}

INSTANTIATE_TEST_SUITE_P(Families, SeamWeldTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

// `cut` (split_along() of a mesh, `copied` its copies' vertices) closed again by a strip of quads of no
// area between each cut edge and its copy: the doubled vertices an extrusion cancelled by the artist leaves,
// joined to their originals by edges of no length.
TestMesh bridged(TestMesh cut, const std::vector<int>& copied, int vertices) {
  std::set<std::pair<int, int>> below;   // directed sides of the polygons on original vertices only
  std::vector<std::pair<int, int>> above;   // directed sides between two copies
  std::size_t offset = 0;
  for (int size : cut.sizes) {
    for (int k = 0; k < size; ++k) {
      const int p = cut.corners[offset + static_cast<std::size_t>(k)], q = cut.corners[offset + static_cast<std::size_t>((k + 1) % size)];
      if (p >= vertices && q >= vertices) above.emplace_back(p, q);
      else if (p < vertices && q < vertices) below.emplace(p, q);
    }
    offset += static_cast<std::size_t>(size);
  }
  for (const auto& [p, q] : above) {
    const int from = copied[static_cast<std::size_t>(p - vertices)], to = copied[static_cast<std::size_t>(q - vertices)];
    if (!below.count({to, from})) continue;
    cut.corners.insert(cut.corners.end(), {q, p, from, to});
    cut.sizes.push_back(4);
  }
  return cut;
}

// Doubled vertices that every keyframe keeps on their originals, joined to them by edges of no length and
// quads of no area, move as one with them: the frames are those of the mesh without them, as exact at the
// keys (an edge of no length has no direction, which left the keys 1e-4 of the diagonal off).
TEST(SeamWeld, DoubledVerticesOnEdgesOfNoLengthMoveAsOne) {
  for (const TestMesh& mesh : {icosphere(2), open_grid(6, 5), quad_grid(6, 5)}) {
    std::vector<int> copied;
    const TestMesh doubled = bridged(split_along(mesh, 1, mesh.positions.col(1).mean(), &copied), copied, mesh.vertex_count());
    ASSERT_GT(doubled.sizes.size(), mesh.sizes.size());
    const std::vector<Points> poses = three_poses(wobbled(mesh.positions));
    ShapeManifold whole(mesh.topology(), stack_poses(poses));
    ShapeManifold with_doubles(doubled.topology(), stacked_with_copies(poses, copied));
    EXPECT_EQ(with_doubles.seam_vertex_count(), static_cast<int>(copied.size()));
    EXPECT_EQ(with_doubles.welded_topology().triangle_count(), mesh.topology().triangle_count());
    const RowMatrix expected = frames_of(whole), frames = frames_of(with_doubles);
    const double scale = (mesh.positions.colwise().maxCoeff() - mesh.positions.colwise().minCoeff()).norm();
    for (Eigen::Index f = 0; f < frames.rows(); ++f) {
      const Points frame = unstack_pose(frames, f);
      EXPECT_LT(max_vertex_distance(frame.topRows(mesh.vertex_count()), unstack_pose(expected, f)), 1e-9 * scale) << "frame " << f;
      for (std::size_t k = 0; k < copied.size(); ++k) EXPECT_EQ(frame.row(mesh.vertex_count() + static_cast<Eigen::Index>(k)), frame.row(copied[k]));
    }
  }
}

// A double-sided card: each vertex of one side moves with its twin on the other. Cut into quads of their own
// (as a flat-shaded card arrives from glTF), each side closes again: a quad's edge pairs with its neighbour's
// on the same side, which faces its way, not with the other side's lying on it.
TEST(SeamWeld, TheSidesOfADoubleSidedCardStayTogether) {
  const TestMesh card = quad_grid(4, 3);
  TestMesh quads;   // every quad of the card with its own four vertices
  std::size_t offset = 0;
  for (std::size_t q = 0; q < card.sizes.size(); ++q) {
    TestMesh one;
    one.positions.resize(card.sizes[q], 3);
    for (int k = 0; k < card.sizes[q]; ++k) {
      one.positions.row(k) = card.positions.row(card.corners[offset + static_cast<std::size_t>(k)]);
      one.corners.push_back(k);
    }
    one.sizes.push_back(card.sizes[q]);
    offset += static_cast<std::size_t>(card.sizes[q]);
    quads = q == 0 ? one : combined(quads, one);
  }
  for (const TestMesh& side : {card, quads}) {
    const TestMesh sides = combined(side, with_flipped_faces(side, 1));
    const int V = side.vertex_count();
    std::vector<Points> poses;
    for (const Points& pose : three_poses(side.positions)) {
      Points both(2 * V, 3);
      both << pose, pose;
      poses.push_back(both);
    }
    ShapeManifold manifold(sides.topology(), stack_poses(poses));
    EXPECT_LE(manifold.welded_topology().vertex_count(), 2 * card.vertex_count()) << "each side in one piece";
    const RowMatrix frames = frames_of(manifold);
    for (Eigen::Index f = 0; f < frames.rows(); ++f) {
      const Points frame = unstack_pose(frames, f);
      EXPECT_EQ(frame.topRows(V), frame.bottomRows(V)) << "frame " << f;
    }
  }
}

// Copies that one keyframe moves apart (closed lips that a key opens) are no seam: every keyframe keeps
// them apart as it has them.
TEST(SeamWeld, CopiesThatAKeyframeMovesApartStayApart) {
  const TestMesh grid = open_grid(6, 5);
  std::vector<int> copied;
  const TestMesh cut = split_along(grid, 0, grid.positions.col(0).mean(), &copied);
  RowMatrix keyframes = stacked_with_copies(three_poses(grid.positions), copied);
  for (std::size_t k = 0; k < copied.size(); ++k) keyframes(2, 3 * (grid.vertex_count() + static_cast<Eigen::Index>(k)) + 2) += 0.05;
  EXPECT_EQ(detail::SeamWeld::find(cut.topology(), keyframes), nullptr);
  const ShapeManifold manifold(cut.topology(), keyframes);
  EXPECT_EQ(manifold.seam_vertex_count(), 0);
  EXPECT_LT(max_vertex_distance(unstack_pose(manifold.sample_weights(RowMatrix::Identity(3, 3)).positions, 2),
                                unstack_pose(keyframes, 2)), 1e-9);
}

// Copies a key keeps a hair apart (float rounding, within 1e-4 of an edge) still move as one, and every key
// stays exactly as it is: each copy gets the blend of its own offset.
TEST(SeamWeld, CopiesAHairApartMoveAsOneAndTheKeysStayExact) {
  const TestMesh grid = open_grid(6, 5);
  std::vector<int> copied;
  const TestMesh cut = split_along(grid, 0, grid.positions.col(0).mean(), &copied);
  RowMatrix keyframes = stacked_with_copies(three_poses(grid.positions), copied);
  const double hair = 1e-6 * mean_edge_length(grid.topology(), grid.positions);
  for (std::size_t k = 0; k < copied.size(); ++k) keyframes(2, 3 * (grid.vertex_count() + static_cast<Eigen::Index>(k))) += hair;
  ShapeManifold manifold(cut.topology(), keyframes);
  EXPECT_EQ(manifold.seam_vertex_count(), static_cast<int>(copied.size()));
  const RowMatrix keys = manifold.sample_weights(RowMatrix::Identity(3, 3)).positions;
  EXPECT_LT((keys - keyframes).cwiseAbs().maxCoeff(), 1e-12);
  const Points frame = manifold.preview_weights(Eigen::Vector3d(0.2, 0.3, 0.5)).positions;
  for (std::size_t k = 0; k < copied.size(); ++k) {
    EXPECT_NEAR((frame.row(grid.vertex_count() + static_cast<Eigen::Index>(k)) - frame.row(copied[k])).norm(), 0.5 * hair, 1e-12);
  }
}

}  // namespace
}  // namespace shape_manifold::test
