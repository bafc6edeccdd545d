#include "shape_manifold/shape_manifold.h"

#include "shape_manifold/layout_relaxation.h"
#include "shape_manifold/rigid_alignment.h"
#include "expect_invalid.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace shape_manifold::test {
namespace {

// Keyframes of a bar twisted by several angles: n poses of one connectivity with large rotations.
struct TwistSet {
  Bar bar;
  RowMatrix keyframes;
};

TwistSet twist_set(const std::vector<double>& degrees) {
  TwistSet set{box_bar(20, 1.0, 0.1), {}};
  std::vector<Points> poses;
  for (double d : degrees) poses.push_back(twisted(set.bar, d * M_PI / 180.0));
  set.keyframes = stack_poses(poses);
  return set;
}

// A 2D layout override in general position for n keyframes.
Points2 spread_points(int n) {
  Points2 points(n, 2);
  for (int j = 0; j < n; ++j) points.row(j) << std::cos(2.4 * j) * (1.0 + 0.1 * j), std::sin(2.4 * j) * (1.0 + 0.1 * j);
  return points;
}

double worst_keyframe_error(const ShapeManifold& manifold, const SequenceResult& frames) {
  double worst = 0.0;
  for (int j = 0; j < manifold.keyframe_count(); ++j) {
    const Points expected = unstack_pose(manifold.keyframes(), j);
    const Points got = unstack_pose(frames.positions, j);
    worst = std::max(worst, max_distance_after_alignment(got, expected) / bounding_box_diagonal(expected));
  }
  return worst;
}

TEST(ShapeManifold, KeyframePointsGiveTheirKeyframeExactly) {
  const TwistSet set = twist_set({0, 90, 200, 300});
  const ShapeManifold manifold(set.bar.mesh.topology(), set.keyframes);
  for (int j = 0; j < manifold.keyframe_count(); ++j) {
    const Eigen::VectorXd weights = manifold.weights_at(manifold.keyframe_points().row(j).transpose());
    EXPECT_NEAR((weights - Eigen::VectorXd::Unit(manifold.keyframe_count(), j)).cwiseAbs().maxCoeff(), 0.0, 1e-9);
  }
  const SequenceResult frames = manifold.sample(manifold.keyframe_points());
  EXPECT_LE(worst_keyframe_error(manifold, frames), 1e-6);
}

TEST(ShapeManifold, WeightsSumToOneAndFeaturesAreTheirBlend) {
  const TwistSet set = twist_set({0, 120, 240});
  const ShapeManifold manifold(set.bar.mesh.topology(), set.keyframes);
  const Eigen::Vector2d centre = manifold.keyframe_points().colwise().mean().transpose();
  const Eigen::VectorXd weights = manifold.weights_at(centre);
  EXPECT_NEAR(weights.sum(), 1.0, 1e-12);
  const Eigen::VectorXd direct = manifold.features().transpose() * weights;
  EXPECT_LE((manifold.features_for(weights) - direct).cwiseAbs().maxCoeff(), 1e-12);
  const Points blend = manifold.reference_for(weights);
  Points expected = Points::Zero(blend.rows(), 3);
  for (int j = 0; j < 3; ++j) expected += weights[j] * unstack_pose(set.keyframes, j);
  EXPECT_LE(max_vertex_distance(blend, expected), 1e-12);
}

// A bar, the same bar three times larger and the bar twisted: blends with negative weights shrink
// lengths through zero (x = (1 - 2t) l for weights (1 + t, -t, 0)).
RowMatrix scaled_and_twisted_keyframes(const Bar& bar) {
  return stack_poses({bar.mesh.positions, Points(3.0 * bar.mesh.positions), twisted(bar, 1.5)});
}

TEST(ShapeManifold, ConvexBlendsKeepTheirLengthsAndNegativeWeightsNeverReachZero) {
  const Bar bar = box_bar(10, 1.0, 0.1);
  const ShapeManifold manifold(bar.mesh.topology(), scaled_and_twisted_keyframes(bar));
  const Eigen::Index E = manifold.features().cols() / 2;
  const Eigen::RowVectorXd shortest = manifold.features().rightCols(E).colwise().minCoeff();
  const Eigen::VectorXd convex = Eigen::Vector3d(0.2, 0.5, 0.3);
  EXPECT_EQ(manifold.features_for(convex), Eigen::VectorXd(manifold.features().transpose() * convex));
  for (double t : {0.4, 0.5, 1.0, 3.0, 100.0}) {
    const Eigen::VectorXd lengths = manifold.features_for(Eigen::Vector3d(1.0 + t, -t, 0.0)).tail(E);
    EXPECT_GE((lengths.transpose() - 0.25 * shortest).minCoeff(), 0.0) << "t " << t;
  }
}

TEST(ShapeManifold, ThreeKeyframesWork) {
  const TwistSet set = twist_set({0, 150, 300});
  const ShapeManifold manifold(set.bar.mesh.topology(), set.keyframes);
  EXPECT_EQ(manifold.control_triangles().rows(), 1);
  const SequenceResult frames = manifold.sample(manifold.keyframe_points());
  EXPECT_LE(worst_keyframe_error(manifold, frames), 1e-6);
}

TEST(ShapeManifold, GivenKeyframePointsOverrideTheLayout) {
  const TwistSet set = twist_set({0, 60, 120, 180, 240});
  const Points2 points = spread_points(5);
  const ShapeManifold manifold(set.bar.mesh.topology(), set.keyframes, {}, points);
  EXPECT_EQ(manifold.keyframe_points(), points);
  const Eigen::VectorXd weights = manifold.weights_at(points.row(3).transpose());
  EXPECT_NEAR(weights[3], 1.0, 1e-9);
}

TEST(ShapeManifold, RowsOfNaNKeepTheComputedPointsBesideTheGivenOnes) {
  // Raw and relaxed layouts alike: the computed rows are the points of the manifold built without any
  // given point, the given rows are used as given, and the domain is drawn over both.
  for (const bool relax : {false, true}) {
    const TwistSet set = twist_set({0, 60, 120, 180, 240, 300});
    ShapeManifoldOptions options;
    options.relax_layout = relax;
    const ShapeManifold computed(set.bar.mesh.topology(), set.keyframes, options);
    Points2 partial = Points2::Constant(6, 2, std::nan(""));
    const Eigen::RowVector2d moved = computed.keyframe_points().colwise().mean() + Eigen::RowVector2d(0.05, -0.02);
    partial.row(2) = moved;
    const ShapeManifold mixed(set.bar.mesh.topology(), set.keyframes, options, partial);
    for (int j = 0; j < 6; ++j) {
      const Eigen::RowVector2d expected = j == 2 ? moved : Eigen::RowVector2d(computed.keyframe_points().row(j));
      EXPECT_EQ(Eigen::RowVector2d(mixed.keyframe_points().row(j)), expected) << "keyframe " << j << ", relax " << relax;
    }
    EXPECT_NEAR(mixed.weights_at(moved.transpose())[2], 1.0, 1e-9);
    const ShapeManifold all_nan(set.bar.mesh.topology(), set.keyframes, options, Points2::Constant(6, 2, std::nan("")));
    EXPECT_EQ(all_nan.keyframe_points(), computed.keyframe_points());
  }
}

TEST(ShapeManifold, RefusesAKeyframePointWithOneNaN) {
  const TwistSet set = twist_set({0, 60, 120, 180, 240});
  Points2 points = spread_points(5);
  points(1, 1) = std::nan("");
  expect_invalid([&] { ShapeManifold(set.bar.mesh.topology(), set.keyframes, {}, points); }, {"row 1 holds one NaN"});
  points(1, 1) = 1e31;
  expect_invalid([&] { ShapeManifold(set.bar.mesh.topology(), set.keyframes, {}, points); }, {"keyframe_points"});
}

TEST(ShapeManifold, RefusesKeyframePointsOnTopOfEachOther) {
  // A point dragged onto another, exactly or as a single-precision copy of it, given or beside computed
  // ones: no control mesh, a message naming both keyframes. Slightly apart is a control mesh still.
  const TwistSet set = twist_set({0, 60, 120, 180, 240});
  const ShapeManifold computed(set.bar.mesh.topology(), set.keyframes);
  for (const double offset : {0.0, 3e-8}) {
    Points2 all = spread_points(5);
    all.row(3) = all.row(1) + Eigen::RowVector2d(offset, 0.0);
    expect_invalid([&] { ShapeManifold(set.bar.mesh.topology(), set.keyframes, {}, all); }, {"keyframes 1 and 3"});
    Points2 one = Points2::Constant(5, 2, std::nan(""));
    one.row(4) = computed.keyframe_points().row(0) + Eigen::RowVector2d(0.0, offset);
    expect_invalid([&] { ShapeManifold(set.bar.mesh.topology(), set.keyframes, {}, one); }, {"keyframes 0 and 4"});
  }
  Points2 apart = spread_points(5);
  apart.row(3) = apart.row(1) + Eigen::RowVector2d(1e-3, 0.0);
  EXPECT_NO_THROW(ShapeManifold(set.bar.mesh.topology(), set.keyframes, {}, apart));
}

TEST(ShapeManifold, RefusesWeightsThatDoNotSumToOne) {
  // Every entry point that takes blend weights: a sum other than 1 would scale lengths and positions.
  const TwistSet set = twist_set({0, 120, 240});
  ShapeManifold manifold(set.bar.mesh.topology(), set.keyframes);
  for (const Eigen::Vector3d& weights : {Eigen::Vector3d(0.5, 0.2, 0.0), Eigen::Vector3d(-1.0, 0.0, 0.0), Eigen::Vector3d::Zero().eval()}) {
    expect_invalid([&] { manifold.features_for(weights); }, {"weights sum to", "must sum to 1"});
    expect_invalid([&] { manifold.reference_for(weights); }, {"weights sum to"});
    expect_invalid([&] { manifold.preview_weights(weights); }, {"weights sum to"});
  }
  RowMatrix rows(2, 3);
  rows << 0.2, 0.3, 0.5, 0.2, 0.3, 0.6;
  expect_invalid([&] { manifold.sample_weights(rows); }, {"weights of row 1 sum to"});
  EXPECT_NO_THROW(manifold.features_for(Eigen::Vector3d(3.0, -1.0, -1.0 + 1e-9)));  // signed, summing to 1 within 1e-6
}

/// The blend (1 - a) layout + a relax_layout(layout), a in {0, 1/4, ..., 1}, that `points` equals, or -1.
double relaxation_amount(const Points2& points, const Points2& layout, const Triangles& triangles) {
  const Points2 relaxed = relax_layout(layout, triangles);
  for (int step = 0; step <= 4; ++step) {
    const double amount = step / 4.0;
    if (((1.0 - amount) * layout + amount * relaxed - points).cwiseAbs().maxCoeff() < 1e-12) return amount;
  }
  return -1.0;
}

bool folds_or_nearly(const LoopSurface& surface, const Points2& points) {
  try {
    return ShapeDomain(surface, points).least_area_ratio() < kNearlyFoldedAreaRatio;
  } catch (const std::invalid_argument&) {
    return true;  // a flipped control triangle
  }
}

TEST(ShapeManifold, RelaxesAComputedLayoutOnlyAsFarAsItsDomainNeeds) {
  // Bars twisted in several patterns: layouts whose raw domains fold (the first three: 80, 120 and 48
  // folded tessellation triangles) and layouts whose raw domains do not (the last two: kept as drawn).
  for (const std::vector<double>& degrees : std::vector<std::vector<double>>{{0, 60, 120, 180, 240, 300},
                                                                            {0, 20, 45, 90, 160, 250, 300, 330},
                                                                            {0, 150, 30, 300, 90, 200, 10},
                                                                            {0, 90, 200, 300},
                                                                            {0, 45, 90, 135, 180}}) {
    const TwistSet set = twist_set(degrees);
    ShapeManifoldOptions raw_options;
    raw_options.relax_layout = false;
    const ShapeManifold raw(set.bar.mesh.topology(), set.keyframes, raw_options);
    EXPECT_EQ(raw.keyframe_points(), compute_layout(layout_features(raw.features()), raw_options.layout));
    const ShapeManifold relaxed(set.bar.mesh.topology(), set.keyframes);
    EXPECT_EQ(relaxed.control_triangles(), raw.control_triangles());
    EXPECT_EQ(relaxed.domain().folded_triangle_count(), 0);
    EXPECT_GE(relaxed.domain().least_area_ratio(), kNearlyFoldedAreaRatio);
    const double amount = relaxation_amount(relaxed.keyframe_points(), raw.keyframe_points(), raw.control_triangles());
    ASSERT_GE(amount, 0.0) << "the keyframe points are no quarter-step blend towards the relaxed drawing";
    if (!folds_or_nearly(raw.surface(), raw.keyframe_points())) EXPECT_EQ(amount, 0.0);
    if (amount > 0.0) {
      const Points2 less = (1.0 - (amount - 0.25)) * raw.keyframe_points() +
                           (amount - 0.25) * relax_layout(raw.keyframe_points(), raw.control_triangles());
      EXPECT_TRUE(folds_or_nearly(raw.surface(), less)) << "relaxed by " << amount << " where " << amount - 0.25 << " sufficed";
    }
  }
}

TEST(ShapeManifold, PreviewMatchesSampleInFastMode) {
  const TwistSet set = twist_set({0, 100, 200, 300});
  ShapeManifoldOptions options;
  options.reconstruction.mode = ReconstructionMode::Fast;
  ShapeManifold manifold(set.bar.mesh.topology(), set.keyframes, options);
  const Eigen::Vector2d point = 0.5 * (manifold.keyframe_points().row(0) + manifold.keyframe_points().row(1)).transpose();
  const ReconstructionResult preview = manifold.preview(point);
  Points2 single(1, 2);
  single.row(0) = point.transpose();
  const SequenceResult sampled = manifold.sample(single, 1);
  const double diagonal = bounding_box_diagonal(preview.positions);
  EXPECT_LE(max_vertex_distance(preview.positions, unstack_pose(sampled.positions, 0)), 1e-9 * diagonal);
}

// Two routes to the accurate frames: a manifold switched from fast to accurate after construction, and
// one built accurate; and back to fast, against one built fast.
TEST(ShapeManifold, ReconstructionOptionsChangeWithoutRebuilding) {
  const TwistSet set = twist_set({0, 60, 130, 200});
  ShapeManifoldOptions fast, accurate;
  fast.reconstruction.mode = ReconstructionMode::Fast;
  accurate.reconstruction.mode = ReconstructionMode::Accurate;
  const MeshTopology& topology = set.bar.mesh.topology();
  ShapeManifold switched(topology, set.keyframes, fast);
  const ShapeManifold built_accurate(topology, set.keyframes, accurate), built_fast(topology, set.keyframes, fast);
  Points2 points(2, 2);
  points.row(0) = 0.5 * (switched.keyframe_points().row(0) + switched.keyframe_points().row(1));
  points.row(1) = (switched.keyframe_points().row(1) + switched.keyframe_points().row(2) + switched.keyframe_points().row(3)) / 3.0;
  const double diagonal = bounding_box_diagonal(unstack_pose(set.keyframes, 0));
  const RowMatrix fast_frames = switched.sample(points, 1).positions;
  switched.set_reconstruction_options(accurate.reconstruction);
  EXPECT_EQ(switched.options().reconstruction.mode, ReconstructionMode::Accurate);
  const RowMatrix accurate_frames = switched.sample(points, 1).positions;
  EXPECT_LE((accurate_frames - built_accurate.sample(points, 1).positions).cwiseAbs().maxCoeff(), 1e-9 * diagonal);
  EXPECT_GT((accurate_frames - fast_frames).cwiseAbs().maxCoeff(), 1e-6 * diagonal);  // the mode did change
  switched.set_reconstruction_options(fast.reconstruction);
  EXPECT_LE((switched.sample(points, 1).positions - built_fast.sample(points, 1).positions).cwiseAbs().maxCoeff(),
            1e-12 * diagonal);
  ReconstructionOptions bad = fast.reconstruction;
  bad.min_relative_height = -1.0;
  EXPECT_THROW(switched.set_reconstruction_options(bad), std::invalid_argument);
}

TEST(ShapeManifold, WeightsChangeContinuouslyAlongALine) {
  const TwistSet set = twist_set({0, 70, 140, 210, 280, 350});
  const ShapeManifold manifold(set.bar.mesh.topology(), set.keyframes);
  const Eigen::Vector2d a = manifold.keyframe_points().row(0).transpose();
  const Eigen::Vector2d b = manifold.keyframe_points().row(3).transpose();
  Eigen::VectorXd previous = manifold.weights_at(a);
  double largest_jump = 0.0;
  for (int k = 1; k <= 400; ++k) {
    const Eigen::VectorXd current = manifold.weights_at(a + (b - a) * (k / 400.0));
    largest_jump = std::max(largest_jump, (current - previous).cwiseAbs().maxCoeff());
    previous = current;
  }
  EXPECT_LT(largest_jump, 0.05);
}

TEST(ShapeManifold, RejectsTooFewKeyframesIdenticalShapesAndBadPoints) {
  const TwistSet two = twist_set({0, 90});
  EXPECT_THROW(ShapeManifold(two.bar.mesh.topology(), two.keyframes), std::invalid_argument);
  TwistSet same = twist_set({0, 90, 180});
  same.keyframes.row(2) = same.keyframes.row(1);
  EXPECT_THROW(ShapeManifold(same.bar.mesh.topology(), same.keyframes), std::invalid_argument);
  const TwistSet set = twist_set({0, 90, 180});
  Points2 collinear(3, 2);
  collinear << 0, 0, 1, 1, 2, 2;
  EXPECT_THROW(ShapeManifold(set.bar.mesh.topology(), set.keyframes, {}, collinear), std::invalid_argument);
  EXPECT_THROW(ShapeManifold(set.bar.mesh.topology(), set.keyframes, {}, spread_points(4)), std::invalid_argument);
  RowMatrix broken = set.keyframes;
  broken(1, 7) = std::nan("");
  EXPECT_THROW(ShapeManifold(set.bar.mesh.topology(), broken), std::invalid_argument);
  const ShapeManifold manifold(set.bar.mesh.topology(), set.keyframes);
  EXPECT_THROW(manifold.weights_at(Eigen::Vector2d(std::nan(""), 0.0)), std::invalid_argument);
  EXPECT_THROW(manifold.features_for(Eigen::VectorXd::Ones(4)), std::invalid_argument);
}

// A bar twisted by several angles with a ball beside it (a rig's eyeball): keyframe j holds the bar's
// twist j and the ball as `ball_turns[j]` turns it about its centre (degrees, about a tilted axis).
struct BarAndBall {
  TestMesh mesh;
  int ball_first_vertex = 0;
  RowMatrix keyframes;
};

BarAndBall bar_and_ball(const std::vector<double>& twists, const std::vector<double>& ball_turns) {
  const Bar bar = box_bar(20, 1.0, 0.1);
  TestMesh ball = icosphere(1);
  ball.positions = 0.2 * ball.positions;
  ball.positions.col(1).array() += 0.6;
  BarAndBall set{combined(bar.mesh, ball), bar.mesh.vertex_count(), {}};
  const Eigen::Vector3d centre = ball.positions.colwise().mean().transpose();
  std::vector<Points> poses;
  for (std::size_t j = 0; j < twists.size(); ++j) {
    Points pose = set.mesh.positions;
    pose.topRows(set.ball_first_vertex) = twisted(bar, twists[j] * M_PI / 180.0);
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(ball_turns[j] * M_PI / 180.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    for (int v = set.ball_first_vertex; v < set.mesh.vertex_count(); ++v) {
      pose.row(v) = (turn * (pose.row(v).transpose() - centre) + centre).transpose();
    }
    poses.push_back(pose);
  }
  set.keyframes = stack_poses(poses);
  return set;
}

TEST(LayoutFeatures, AMeshOfOnePieceGetsItsLengthsAndAnglesOnly) {
  for (const MeshFamily& family : mesh_families()) {
    const MeshTopology topology = family.mesh.topology();
    if (topology.report().piece_count != 1 || topology.report().loose_vertex_count != 0) continue;
    std::mt19937 random(3);
    const RowMatrix keyframes = stack_poses({family.mesh.positions, jittered(family.mesh.positions, 0.05, random),
                                             jittered(family.mesh.positions, 0.05, random)});
    const RowMatrix features = pose_features(topology, keyframes);
    EXPECT_EQ(layout_features(topology, keyframes, features), layout_features(features)) << family.name;
  }
}

// The placement columns measure how far the ball turns and moves against the bar, by two routes: the
// turn and shift that made the keyframes, and the columns.
TEST(LayoutFeatures, PiecesAreToldApartByHowTheySitAgainstTheLargest) {
  const BarAndBall set = bar_and_ball({0, 0, 0, 0}, {0, 0, 25, 0});
  RowMatrix keyframes = set.keyframes;
  std::mt19937 random(5);
  const RigidMotion whole = random_motion(random, 2.0);
  keyframes.row(1) = stack_poses({moved(unstack_pose(keyframes, 1), whole)});  // all of it moved: no change
  Points shifted = unstack_pose(keyframes, 3);
  const Eigen::RowVector3d shift(0.05, -0.02, 0.01);
  shifted.bottomRows(set.mesh.vertex_count() - set.ball_first_vertex).rowwise() += shift;
  keyframes.row(3) = stack_poses({moved(shifted, whole)});
  const MeshTopology topology = set.mesh.topology();
  const RowMatrix features = pose_features(topology, keyframes);
  const RowMatrix combined = layout_features(topology, keyframes, features);
  ASSERT_EQ(combined.cols(), features.cols() + 12);
  const Eigen::Index E = topology.edge_count();
  int ball_edges = 0;
  for (Eigen::Index e = 0; e < E; ++e) ball_edges += topology.edges()(e, 0) >= set.ball_first_vertex;
  const double weight = std::sqrt(static_cast<double>(ball_edges));
  const double mean_length = features.rightCols(E).mean();
  const RowMatrix placement = combined.rightCols(12);
  EXPECT_LT(placement.row(1).norm(), 1e-9 * weight);
  EXPECT_NEAR(placement.row(2).head<9>().norm(), weight * 2.0 * std::sin(12.5 * M_PI / 180.0), 1e-9 * weight);
  EXPECT_LT(placement.row(2).tail<3>().norm(), 1e-9 * weight);
  EXPECT_LT(placement.row(3).head<9>().norm(), 1e-9 * weight);
  EXPECT_NEAR(placement.row(3).tail<3>().norm(), weight * shift.norm() / mean_length, 1e-9 * weight);
  EXPECT_EQ(combined.leftCols(features.cols()), layout_features(features));
}

// The whole mesh's own turn and move count in the shape-change features, by two routes: the motion that
// made the keyframes, and the last 12 columns; the layout's columns before them are left as they were.
TEST(ShapeChangeFeatures, TheWholeMeshTurningAndMovingCountsAsItsPiecesDo) {
  for (const MeshFamily& family : mesh_families()) {
    const MeshTopology topology = family.mesh.topology();
    if (topology.triangle_count() == 0) continue;
    std::mt19937 random(11);
    const RigidMotion whole = random_motion(random, 2.0);
    const RowMatrix keyframes = stack_poses({family.mesh.positions, moved(family.mesh.positions, whole),
                                             jittered(family.mesh.positions, 0.02, random)});
    const RowMatrix features = pose_features(topology, keyframes);
    const RowMatrix combined = shape_change_features(topology, keyframes, features);
    const RowMatrix layout = layout_features(topology, keyframes, features);
    ASSERT_EQ(combined.cols(), layout.cols() + 12) << family.name;
    EXPECT_EQ(combined.leftCols(layout.cols()), layout) << family.name;
    // The largest piece's edges weigh its columns, as a piece's edges weigh its own (layout_features()).
    std::vector<int> loose;
    const std::vector<std::vector<int>> pieces = piece_vertices(topology, &loose);
    const auto largest = std::max_element(pieces.begin(), pieces.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });
    const int piece = static_cast<int>(largest - pieces.begin());
    int edges = 0;
    for (Eigen::Index e = 0; e < topology.edge_count(); ++e) edges += topology.vertex_piece()[topology.edges()(e, 0)] == piece;
    const double weight = std::sqrt(static_cast<double>(edges));
    const double angle = Eigen::AngleAxisd(whole.rotation).angle();
    EXPECT_NEAR(combined.row(1).tail<12>().head<9>().norm(), weight * 2.0 * std::sin(angle / 2.0), 1e-9 * weight) << family.name;
    Eigen::Vector3d start = Eigen::Vector3d::Zero();
    for (int v : *largest) start += family.mesh.positions.row(v).transpose();
    start /= static_cast<double>(largest->size());
    const Eigen::Vector3d end = whole.rotation * start + whole.translation;
    const double mean_length = features.rightCols(topology.edge_count()).mean();
    EXPECT_NEAR(combined.row(1).tail<3>().norm(), weight * (end - start).norm() / mean_length, 1e-9 * weight) << family.name;
    EXPECT_LT(combined.row(0).tail<12>().norm(), 1e-12) << family.name;
  }
}

// Turns just short of and just past half a turn are near each other (a rotation vector would put them
// 2 pi apart), and a turn counts as much as the same turn back.
TEST(LayoutFeatures, TurnsThroughHalfATurnStayClose) {
  const BarAndBall set = bar_and_ball({0, 0, 0, 0}, {0, 179, 181, -179});
  const MeshTopology topology = set.mesh.topology();
  const RowMatrix placement = layout_features(topology, set.keyframes, pose_features(topology, set.keyframes)).rightCols(12);
  int ball_edges = 0;
  for (Eigen::Index e = 0; e < topology.edge_count(); ++e) ball_edges += topology.edges()(e, 0) >= set.ball_first_vertex;
  const double weight = std::sqrt(static_cast<double>(ball_edges));
  EXPECT_NEAR((placement.row(1) - placement.row(2)).norm(), weight * 2.0 * std::sin(M_PI / 180.0), 1e-9 * weight);
  EXPECT_NEAR(placement.row(3).norm(), placement.row(1).norm(), 1e-9 * weight);
}

// A vertex on no face counts by its displacement against the largest piece, turned with it: keys that
// move only it are told apart, and turning the whole mesh changes nothing.
TEST(LayoutFeatures, LooseVerticesCountByTheirDisplacement) {
  const TestMesh mesh = with_loose_vertex(icosphere(1), 20);
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(9);
  const RigidMotion whole = random_motion(random, 2.0);
  Points shifted = mesh.positions;
  shifted.row(20) += Eigen::RowVector3d(0.3, 0.0, 0.0);
  const RowMatrix keyframes = stack_poses({mesh.positions, moved(mesh.positions, whole), moved(shifted, whole)});
  const RowMatrix features = pose_features(topology, keyframes);
  const RowMatrix combined = layout_features(topology, keyframes, features);
  ASSERT_EQ(combined.cols(), features.cols() + 3);
  const double mean_length = features.rightCols(topology.edge_count()).mean();
  EXPECT_LT(combined.row(1).tail<3>().norm(), 1e-9);
  EXPECT_NEAR(combined.row(2).tail<3>().norm(), 0.3 / mean_length, 1e-9);
}

// Keys that differ only in how a piece sits (a rig's "eyes look left" against its rest) are laid out
// apart, and the manifold passes through each of them.
TEST(ShapeManifold, BuildsKeysThatDifferOnlyInHowAPieceSits) {
  const BarAndBall set = bar_and_ball({0, 90, 200, 0, 300}, {0, 0, 0, 25, 0});
  const MeshTopology topology = set.mesh.topology();
  const RowMatrix features = pose_features(topology, set.keyframes);
  EXPECT_LT((features.row(3) - features.row(0)).norm(), 1e-9 * features.row(0).norm()) << "only the ball turns";
  for (LayoutMethod method : {LayoutMethod::LLE, LayoutMethod::Isomap, LayoutMethod::LTSA}) {
    ShapeManifoldOptions options;
    options.layout.method = method;
    options.reconstruction.mode = ReconstructionMode::Fast;
    const ShapeManifold manifold(topology, set.keyframes, options);
    EXPECT_GT((manifold.keyframe_points().row(3) - manifold.keyframe_points().row(0)).norm(), 1e-3);
    const SequenceResult frames = manifold.sample(manifold.keyframe_points());
    for (int j = 0; j < manifold.keyframe_count(); ++j) {
      EXPECT_LT(max_vertex_distance(unstack_pose(frames.positions, j), unstack_pose(set.keyframes, j)), 1e-6) << j;
    }
  }
}

TEST(ShapeManifold, NamesKeyframeCoordinatesTooLargeToComputeWith) {
  // 3.4e38 is float32's largest value, which Blender stores for a coordinate that overflowed.
  for (double huge : {1e80, 1e160, 3.4e38}) {
    TwistSet set = twist_set({0, 90, 180});
    set.keyframes(2, 5) = huge;
    expect_invalid([&] { ShapeManifold(set.bar.mesh.topology(), set.keyframes); },
                   {"keyframes row 2", "too large to compute with"});
  }
}

// Which vertices worst_agreed_distance() measures on a segment: those on an edge that its two keys have
// alike; those with all their neighbours alike too (the inside of a part the keys agree on); those of
// pieces the keys have alike as a whole.
enum class Agreed { Vertices, Regions, Pieces };

// Keys in order rest, first part, both, second part (local_keys()): on each segment, the largest
// distance over the frames of an agreed vertex from where the segment's two keys have it, over the
// diagonal.
double worst_agreed_distance(const LocalKeys& keys, const KeyframeSequence& sequence, const std::vector<double>& parameters,
                             const RowMatrix& frames, Agreed measured = Agreed::Vertices) {
  const MeshTopology& topology = keys.topology;
  const int V = topology.vertex_count();
  const auto& edges = topology.edges();
  double worst = 0.0;
  for (std::size_t f = 0; f < parameters.size(); ++f) {
    const int segment = std::min(static_cast<int>(parameters[f]), sequence.segment_count() - 1);
    const Points from = unstack_pose(keys.keyframes, sequence.order()[segment]);
    const Points to = unstack_pose(keys.keyframes, sequence.order()[segment + 1]);
    const Points frame = unstack_pose(frames, static_cast<Eigen::Index>(f));
    std::vector<char> alike(V), counted(V, 0);
    for (int v = 0; v < V; ++v) alike[v] = from.row(v) == to.row(v);
    if (measured == Agreed::Pieces) {
      std::vector<char> piece_alike(static_cast<std::size_t>(topology.report().piece_count), 1);
      for (int v = 0; v < V; ++v) {
        if (topology.vertex_piece()[v] >= 0 && !alike[v]) piece_alike[topology.vertex_piece()[v]] = 0;
      }
      for (int v = 0; v < V; ++v) counted[v] = topology.vertex_piece()[v] >= 0 && piece_alike[topology.vertex_piece()[v]];
    } else {
      for (int e = 0; e < topology.edge_count(); ++e) {
        for (int side = 0; side < 2; ++side) counted[edges(e, side)] = alike[edges(e, side)];
      }
      for (int e = 0; measured == Agreed::Regions && e < topology.edge_count(); ++e) {
        if (!alike[edges(e, 0)] || !alike[edges(e, 1)]) counted[edges(e, 0)] = counted[edges(e, 1)] = 0;
      }
    }
    for (int v = 0; v < V; ++v) {
      if (counted[v]) worst = std::max(worst, (frame.row(v) - from.row(v)).norm());
    }
  }
  return worst / bounding_box_diagonal(unstack_pose(keys.keyframes, 0));
}

class SequenceFamilyTest : public ::testing::TestWithParam<MeshFamily> {};

// What a segment's two keys agree on (the part the other key moves) stays where they have it: the
// weights alone lean it towards the next key's.
TEST_P(SequenceFamilyTest, WhatTwoConsecutiveKeysAgreeOnStaysStillBetweenThem) {
  const LocalKeys keys = local_keys(GetParam().mesh);
  const ShapeManifold manifold(keys.topology, keys.keyframes);
  const KeyframeSequence sequence(4, {0, 1, 3, 2});
  const std::vector<double> parameters = sequence.parameters_per_segment(8);
  const RowMatrix along = manifold.sample_sequence(sequence, parameters).positions;
  const RowMatrix by_weights = manifold.sample_weights(sequence.weights(parameters)).positions;
  const double leaning = worst_agreed_distance(keys, sequence, parameters, by_weights);
  EXPECT_GT(leaning, 1e-3);
  EXPECT_LE(worst_agreed_distance(keys, sequence, parameters, along), 0.35 * leaning);
  // The inside of what they agree on is held there; next to the moving part it takes up a little of its misfit.
  EXPECT_GT(worst_agreed_distance(keys, sequence, parameters, by_weights, Agreed::Regions), 1e-3);
  EXPECT_LE(worst_agreed_distance(keys, sequence, parameters, along, Agreed::Regions), 1e-12);
}

// A piece that a segment's two keys leave where they have it stays there between them, though another
// key moves it: the weights alone place it partly where the next key has it.
TEST(ShapeManifold, APieceThatTwoConsecutiveKeysAgreeOnStaysStillBetweenThem) {
  int checked = 0;
  for (const MeshFamily& family : mesh_families()) {
    const LocalKeys keys = piece_keys(family.mesh);
    if (keys.topology.report().piece_count < 2) continue;
    ++checked;
    ShapeManifold manifold(keys.topology, keys.keyframes);
    const KeyframeSequence sequence(4, {0, 1, 3, 2});
    const std::vector<double> parameters = sequence.parameters_per_segment(8);
    const RowMatrix frames = manifold.sample_sequence(sequence, parameters).positions;
    const RowMatrix by_weights = manifold.sample_weights(sequence.weights(parameters)).positions;
    EXPECT_GT(worst_agreed_distance(keys, sequence, parameters, by_weights, Agreed::Pieces), 1e-3) << family.name;
    EXPECT_LE(worst_agreed_distance(keys, sequence, parameters, frames, Agreed::Pieces), 1e-12) << family.name;
    for (std::size_t f = 0; f < parameters.size(); ++f) {
      const Points preview = manifold.preview_sequence(sequence, parameters[f]).positions;
      EXPECT_LE(max_vertex_distance(preview, unstack_pose(frames, static_cast<Eigen::Index>(f))), 1e-9) << family.name << " " << f;
    }
  }
  EXPECT_GE(checked, 1);
}

// Two routes to a sequence's frame: the warm-started preview and the sampled frames; and the keys.
TEST_P(SequenceFamilyTest, PreviewOfASequenceMatchesItsFramesAndHitsTheKeys) {
  const LocalKeys keys = local_keys(GetParam().mesh);
  ShapeManifold manifold(keys.topology, keys.keyframes);
  const KeyframeSequence sequence(4, {0, 1, 3, 2});
  const std::vector<double> parameters = sequence.parameters_per_segment(4);
  const SequenceResult frames = manifold.sample_sequence(sequence, parameters, 1);
  const double diagonal = bounding_box_diagonal(unstack_pose(keys.keyframes, 0));
  for (std::size_t f = 0; f < parameters.size(); ++f) {
    const Points frame = unstack_pose(frames.positions, static_cast<Eigen::Index>(f));
    EXPECT_LE(max_vertex_distance(manifold.preview_sequence(sequence, parameters[f]).positions, frame), 1e-9 * diagonal) << f;
    if (f % 4 == 0) {
      const Points key = unstack_pose(keys.keyframes, sequence.order()[f / 4]);
      EXPECT_LE(max_distance_after_alignment(frame, key), 1e-9 * diagonal) << "key " << f / 4;
    }
  }
}

// Two routes to a turned sequence's frames: the frames of turned keys, and the frames turned.
TEST_P(SequenceFamilyTest, FramesTurnWithTheKeys) {
  const LocalKeys keys = local_keys(GetParam().mesh);
  std::mt19937 random(5);
  const Eigen::Matrix3d turn = random_rotation(random);
  std::vector<Points> turned_poses;
  for (Eigen::Index j = 0; j < keys.keyframes.rows(); ++j) turned_poses.push_back(unstack_pose(keys.keyframes, j) * turn.transpose());
  const RowMatrix turned = stack_poses(turned_poses);
  const KeyframeSequence sequence(4, {0, 1, 3, 2});
  const std::vector<double> parameters = sequence.parameters_per_segment(4);
  const SequenceResult frames = ShapeManifold(keys.topology, keys.keyframes).sample_sequence(sequence, parameters, 1);
  const SequenceResult turned_frames = ShapeManifold(keys.topology, turned).sample_sequence(sequence, parameters, 1);
  const double diagonal = bounding_box_diagonal(unstack_pose(keys.keyframes, 0));
  for (std::size_t f = 0; f < parameters.size(); ++f) {
    const Points expected = unstack_pose(frames.positions, static_cast<Eigen::Index>(f)) * turn.transpose();
    EXPECT_LE(max_vertex_distance(unstack_pose(turned_frames.positions, static_cast<Eigen::Index>(f)), expected), 1e-9 * diagonal) << f;
  }
}

INSTANTIATE_TEST_SUITE_P(Families, SequenceFamilyTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

TEST(ShapeManifold, RefusesASequenceOverOtherKeyframes) {
  const TwistSet set = twist_set({0, 100, 200});
  ShapeManifold manifold(set.bar.mesh.topology(), set.keyframes);
  const KeyframeSequence other(4, {0, 1, 2, 3});
  expect_invalid([&] { manifold.sample_sequence(other, {0.5}); }, {"runs over 4 keyframes", "has 3"});
  expect_invalid([&] { manifold.preview_sequence(other, 0.5); }, {"runs over 4 keyframes"});
  const KeyframeSequence sequence(3, {0, 1, 2});
  expect_invalid([&] { manifold.sample_sequence(sequence, {2.5}); }, {"outside [0, 2]"});
}

// Paper-scale sets end to end: every keyframe (rest shapes included) comes back from its own point.
class SharedSetManifoldTest : public ::testing::TestWithParam<std::string> {};

/// The manifold of a shared pose set (every pose a keyframe), with fast reconstruction.
std::unique_ptr<ShapeManifold> shared_set_manifold(const std::string& name) {
  const PoseSet set = load_pose_set(name);
  ShapeManifoldOptions options;
  options.reconstruction.mode = ReconstructionMode::Fast;
  auto manifold = std::make_unique<ShapeManifold>(set.topology(), stack_poses(set.poses), options);
  EXPECT_EQ(manifold->keyframe_count(), static_cast<int>(set.poses.size()));
  return manifold;
}

TEST_P(SharedSetManifoldTest, KeyframesAreReproducedEndToEnd) {
  SKIP_WITHOUT_DATASET(GetParam());
  const auto manifold_pointer = shared_set_manifold(GetParam());
  const ShapeManifold& manifold = *manifold_pointer;
  EXPECT_LE(worst_keyframe_error(manifold, manifold.sample(manifold.keyframe_points())), 1e-6);
}

std::string set_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name) c = c == '-' ? '_' : c;
  return name;
}

INSTANTIATE_TEST_SUITE_P(SharedSets, SharedSetManifoldTest, ::testing::Values("horse-poses", "cat-poses"), set_name);

// The LLE layouts of real sets put slivers on the hull, over which the raw domain folds (horse 238
// of 3840 tessellation triangles, lion 529 of 3072); the domain of the default, relaxed where needed,
// must not fold, and weights must change without jumps along lines between any two keyframes.
class SharedSetDomainTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedSetDomainTest, RelaxedDomainIsUnfoldedAndContinuous) {
  SKIP_WITHOUT_DATASET(GetParam());
  const auto manifold_pointer = shared_set_manifold(GetParam());
  const ShapeManifold& manifold = *manifold_pointer;
  EXPECT_EQ(manifold.domain().folded_triangle_count(), 0);
  const Points2& points = manifold.keyframe_points();
  const double step = 1e-3 * (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < points.rows(); ++j) {
      const Eigen::Vector2d a = points.row(i).transpose(), b = points.row(j).transpose();
      const int steps = static_cast<int>(std::ceil((b - a).norm() / step));
      Eigen::VectorXd previous = manifold.weights_at(a);
      for (int k = 1; k <= steps; ++k) {
        const Eigen::VectorXd current = manifold.weights_at(a + (b - a) * (static_cast<double>(k) / steps));
        // Weights are Lipschitz in the point: a step of 1/1000 of the domain moves them by far less than 0.05.
        ASSERT_LT((current - previous).cwiseAbs().maxCoeff(), 0.05) << "keyframes " << i << "-" << j << " step " << k;
        previous = current;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(SharedSets, SharedSetDomainTest,
                         ::testing::Values("lion-poses", "cat-poses", "horse-poses", "face-poses"), set_name);

}  // namespace
}  // namespace shape_manifold::test
