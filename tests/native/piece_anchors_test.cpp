#include "manifold/piece_anchors.h"

#include "shape_manifold/keyframe_sequence.h"
#include "shape_manifold/shape_manifold.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace shape_manifold::test {
namespace {

// A bar twisted further at each key, with small square cards (a character's lashes) just off some of its
// vertices, each carried by its vertex, unturned, in every key: what a rig's cards do at its keys. One
// more card floats far from the bar (a prop of its own).
struct CardedBar {
  TestMesh mesh;
  int bar_vertices = 0;
  std::vector<int> carriers;  // the bar vertex of each card near it, in card order
  RowMatrix keyframes;
};

constexpr double kGap = 0.01;

CardedBar carded_bar(const std::vector<double>& degrees, bool cards_still = false) {
  const Bar bar = box_bar(20, 1.0, 0.1);
  CardedBar set{bar.mesh, bar.mesh.vertex_count(), {}, {}};
  for (int v = 3; v < set.bar_vertices; v += 9) set.carriers.push_back(v);
  TestMesh card = open_grid(1, 1);
  card.positions *= 0.01;
  const int cards = static_cast<int>(set.carriers.size()) + 1;
  for (int c = 0; c < cards; ++c) set.mesh = combined(set.mesh, card);
  std::vector<Points> poses;
  for (double d : degrees) {
    Points pose = set.mesh.positions;
    pose.topRows(set.bar_vertices) = twisted(bar, d * M_PI / 180.0);
    for (int c = 0; c < cards; ++c) {
      const bool far = c + 1 == cards;
      Eigen::RowVector3d root(0.0, 5.0, 5.0);
      if (!far) root = (cards_still ? set.mesh.positions : pose).row(set.carriers[c]) + Eigen::RowVector3d(0, 0, kGap);
      for (int k = 0; k < 4; ++k) pose.row(set.bar_vertices + 4 * c + k) = root + card.positions.row(k);
    }
    poses.push_back(pose);
  }
  set.keyframes = stack_poses(poses);
  return set;
}

// Frames of the keys in order, 8 a step, with or without carrying: by the sequence's weights, or as the
// sequence's own frames; with or without holding still vertices.
RowMatrix frames_of(const CardedBar& set, bool carry, bool as_sequence = false, bool hold = true) {
  ShapeManifoldOptions options;
  options.carry_small_pieces = carry;
  options.hold_still_vertices = hold;
  options.reconstruction.mode = ReconstructionMode::Fast;
  const ShapeManifold manifold(set.mesh.topology(), set.keyframes, options);
  std::vector<int> order(static_cast<std::size_t>(manifold.keyframe_count()));
  for (std::size_t j = 0; j < order.size(); ++j) order[j] = static_cast<int>(j);
  const KeyframeSequence sequence(manifold.keyframe_count(), order, false);
  const std::vector<double> parameters = sequence.parameters_per_segment(8);
  return as_sequence ? manifold.sample_sequence(sequence, parameters).positions
                     : manifold.sample_weights(sequence.weights(parameters)).positions;
}

// Largest change over the frames of the distance from each card's root to its carrier.
double largest_gap_change(const CardedBar& set, const RowMatrix& frames) {
  double largest = 0.0;
  for (Eigen::Index f = 0; f < frames.rows(); ++f) {
    const Points frame = unstack_pose(frames, f);
    for (std::size_t c = 0; c < set.carriers.size(); ++c) {
      const double gap = (frame.row(set.bar_vertices + 4 * static_cast<int>(c)) - frame.row(set.carriers[c])).norm();
      largest = std::max(largest, std::abs(gap - kGap));
    }
  }
  return largest;
}

TEST(PieceAnchors, AnchorsEveryCardNearALargerPieceAndNothingElse) {
  const CardedBar set = carded_bar({0, 90, 200, 300});
  const detail::PieceAnchors anchors(set.mesh.topology(), set.keyframes);
  EXPECT_EQ(anchors.anchored_count(), static_cast<int>(set.carriers.size())) << "the far card and the bar are free";
  for (const MeshFamily& family : mesh_families()) {
    const MeshTopology topology = family.mesh.topology();
    const RowMatrix keyframes = stack_poses({family.mesh.positions, family.mesh.positions});
    const detail::PieceAnchors own(topology, keyframes);
    // two_pieces: a sphere and a cloth 5 apart, too far to ride on each other.
    EXPECT_EQ(own.anchored_count(), 0) << family.name;
  }
}

// The halves of a bar cut open along its length (as an import splits a mesh at its UV seams) are no cards
// on each other's surface: neither rides on the other, whose few anchors next to its centroid would swing
// it by their fit's turn; the cards on the cut bar still ride on it.
TEST(PieceAnchors, PiecesOfAlikeSizeRideOnNoneOfEachOther) {
  const Bar bar = box_bar(20, 1.0, 0.1);
  std::vector<int> copied;
  const TestMesh halves = split_along(bar.mesh, 1, 0.0, &copied);
  ASSERT_FALSE(copied.empty());
  std::vector<Points> poses;
  for (double degrees : {0.0, 90.0, 200.0}) poses.push_back(with_copies(twisted(bar, degrees * M_PI / 180.0), copied));
  const MeshTopology topology = halves.topology();
  ASSERT_EQ(topology.report().piece_count, 2);
  EXPECT_EQ(detail::PieceAnchors(topology, stack_poses(poses)).anchored_count(), 0);
  CardedBar set = carded_bar({0, 90, 200});
  const TestMesh cut_cards = split_along(set.mesh, 1, 0.0, &copied);
  std::vector<Points> carded;
  for (Eigen::Index j = 0; j < set.keyframes.rows(); ++j) carded.push_back(with_copies(unstack_pose(set.keyframes, j), copied));
  EXPECT_EQ(detail::PieceAnchors(cut_cards.topology(), stack_poses(carded)).anchored_count(),
            static_cast<int>(set.carriers.size())) << "the cards, on either half";
}

// Carried, the cards keep to the surface they sit on between keys; on their own they drift off it, as
// far as the reconstruction departs from the vertex blend there. Keys are exact either way, the cards
// stay rigid, and the far card and the bar do not change.
TEST(PieceAnchors, CarriedCardsKeepToTheSurfaceTheySitOn) {
  const CardedBar set = carded_bar({0, 90, 200, 300});
  const RowMatrix carried = frames_of(set, true), alone = frames_of(set, false);
  const double drift_carried = largest_gap_change(set, carried), drift_alone = largest_gap_change(set, alone);
  EXPECT_GT(drift_alone, 0.3 * kGap) << "the test needs cards that drift on their own";
  EXPECT_LT(drift_carried, 0.25 * drift_alone);
  const MeshTopology topology = set.mesh.topology();
  for (int j = 0; j < 4; ++j) {
    EXPECT_LT(max_vertex_distance(unstack_pose(carried, 8 * j), unstack_pose(set.keyframes, j)), 1e-9) << "key " << j;
  }
  for (Eigen::Index f = 0; f < carried.rows(); ++f) {
    const Points frame = unstack_pose(carried, f), other = unstack_pose(alone, f);
    for (int e = 0; e < topology.edge_count(); ++e) {
      const int a = topology.edges()(e, 0), b = topology.edges()(e, 1);
      if (a < set.bar_vertices) continue;
      const double rest = (set.mesh.positions.row(a) - set.mesh.positions.row(b)).norm();
      EXPECT_NEAR((frame.row(a) - frame.row(b)).norm(), rest, 1e-9) << "card edge " << e << " frame " << f;
    }
    EXPECT_EQ(frame.topRows(set.bar_vertices), other.topRows(set.bar_vertices));
    EXPECT_EQ(frame.bottomRows(4), other.bottomRows(4)) << "the far card";
  }
}

// Largest distance over the frames of a card vertex from its rest place.
double largest_card_move(const CardedBar& set, const RowMatrix& frames) {
  const Points rest = unstack_pose(set.keyframes, 0);
  const Eigen::Index cards = rest.rows() - set.bar_vertices;
  double largest = 0.0;
  for (Eigen::Index f = 0; f < frames.rows(); ++f) {
    const Points frame = unstack_pose(frames, f);
    largest = std::max(largest, (frame.bottomRows(cards) - rest.bottomRows(cards)).rowwise().norm().maxCoeff());
  }
  return largest;
}

// Cards that every key leaves where they are (eyes while the lids blink) follow only the part of the
// surface next to them that the keys leave where it is too (here the bar's untwisted end): carried along
// by all of it, they would follow its departure from the vertex blend where the bar turns under them.
TEST(PieceAnchors, CardsTheKeysLeaveWhereTheyAreFollowOnlyWhatTheKeysLeaveToo) {
  const CardedBar set = carded_bar({0, 90, 200, 300}, true);
  for (bool as_sequence : {false, true}) {
    const double riding = largest_card_move(set, frames_of(set, true, as_sequence, false));
    EXPECT_GT(riding, 0.01) << "the test needs cards that ride far on the turning bar";
    EXPECT_LT(largest_card_move(set, frames_of(set, true, as_sequence)), 0.02 * riding) << (as_sequence ? "sequence" : "weights");
  }
}

// A mesh of one piece comes out bitwise the same with carrying on or off.
TEST(PieceAnchors, OnePieceIsUntouched) {
  const Bar bar = box_bar(20, 1.0, 0.1);
  CardedBar set{bar.mesh, bar.mesh.vertex_count(), {}, stack_poses({twisted(bar, 0.0), twisted(bar, 1.5), twisted(bar, 3.5)})};
  EXPECT_EQ(frames_of(set, true), frames_of(set, false));
}

}  // namespace
}  // namespace shape_manifold::test
