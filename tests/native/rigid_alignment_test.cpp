#include "shape_manifold/rigid_alignment.h"

#include "expect_invalid.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>
#include <stdexcept>

namespace shape_manifold::test {
namespace {

const Eigen::VectorXd kUnitWeights;  // empty: every vertex weighs 1

Points random_points(int count, std::mt19937& random) {
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  Points points(count, 3);
  for (Eigen::Index i = 0; i < points.size(); ++i) points.data()[i] = coordinate(random);
  return points;
}

void expect_proper_rotation(const Eigen::Matrix3d& rotation) {
  EXPECT_LT((rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(rotation.determinant(), 1.0, 1e-12);
}

void expect_same_motion(const RigidMotion& actual, const RigidMotion& expected) {
  EXPECT_LT((actual.rotation - expected.rotation).norm(), 1e-12);
  EXPECT_LT((actual.translation - expected.translation).norm(), 1e-11);
}

TEST(RigidAlignment, FitRecoversRandomMotions) {
  std::mt19937 random(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Points source = random_points(25, random);
    const RigidMotion motion = random_motion(random, 10.0);
    const RigidMotion fitted = fit_rigid_motion(source, moved(source, motion), kUnitWeights);
    expect_proper_rotation(fitted.rotation);
    expect_same_motion(fitted, motion);
  }
}

TEST(RigidAlignment, WeightedFitOverListedRowsIgnoresEveryOtherRow) {
  std::mt19937 random(5);
  const Points source = random_points(30, random);
  const RigidMotion motion = random_motion(random, 3.0);
  Points target = moved(source, motion);
  std::vector<int> rows;
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(source.rows());
  for (int v = 0; v < source.rows(); ++v) {
    if (v % 3 == 0) {
      target.row(v) = random_points(1, random).row(0) * 50.0;  // outliers the fit must not see
    } else {
      rows.push_back(v);
      weights[v] = 0.5 + v;
    }
  }
  expect_same_motion(fit_rigid_motion(source, target, weights, rows), motion);
  expect_same_motion(fit_rigid_motion(source, target, weights), motion);  // outliers weigh 0
}

// A fit over listed rows reads only them: values outside them, however bad, change nothing, and a bad
// value inside them is refused, naming its row.
TEST(RigidAlignment, FitOverRowsReadsOnlyThem) {
  std::mt19937 random(11);
  const Points source = random_points(12, random);
  const RigidMotion motion = random_motion(random, 2.0);
  const Points target = moved(source, motion);
  const std::vector<int> rows = {1, 2, 4, 5, 7, 8, 10};
  Points bad_source = source;
  Points bad_target = target;
  Eigen::VectorXd weights = Eigen::VectorXd::Ones(source.rows());
  bad_source(0, 0) = std::numeric_limits<double>::quiet_NaN();
  bad_target(3, 2) = 1e80;
  weights[6] = -1.0;
  expect_same_motion(fit_rigid_motion(bad_source, bad_target, weights, rows), motion);
  bad_source(4, 1) = std::numeric_limits<double>::infinity();
  expect_invalid([&] { fit_rigid_motion(bad_source, target, weights, rows); }, {"fit_rigid_motion: source row 4", "NaN or infinite"});
  bad_target(8, 0) = -1e80;
  expect_invalid([&] { fit_rigid_motion(source, bad_target, weights, rows); }, {"fit_rigid_motion: target row 8", "too large"});
  weights[7] = -1.0;
  expect_invalid([&] { fit_rigid_motion(source, target, weights, rows); }, {"weights must be finite and non-negative"});
}

TEST(RigidAlignment, ZeroTotalWeightGivesTheIdentity) {
  std::mt19937 random(9);
  const Points source = random_points(10, random);
  const RigidMotion fitted =
      fit_rigid_motion(source, moved(source, random_motion(random, 1.0)), Eigen::VectorXd::Zero(10));
  expect_same_motion(fitted, RigidMotion{});
}

TEST(RigidAlignment, DegenerateTargetsStillGiveProperRotationsThatFitThem) {
  std::mt19937 random(13);
  Points planar = random_points(12, random);
  planar.col(2).setZero();
  Points mirrored_in_plane = planar;  // a reflection within the plane is a half turn in space
  mirrored_in_plane.col(0) *= -1.0;
  Points line = Points::Zero(8, 3);
  line.col(0) = Eigen::VectorXd::LinSpaced(8, -1.0, 2.0);
  const Points single = random_points(1, random);
  for (const Points& source : {planar, mirrored_in_plane, line, single}) {
    const RigidMotion motion = random_motion(random, 2.0);
    const Points target = moved(source, motion);
    const RigidMotion fitted = fit_rigid_motion(source, target, kUnitWeights);
    expect_proper_rotation(fitted.rotation);
    EXPECT_LT(max_vertex_distance(moved(source, fitted), target), 1e-12);
  }
  Points mirrored_in_space = random_points(12, random);  // best orthogonal fit is improper
  const Points source = mirrored_in_space;
  mirrored_in_space.col(2) *= -1.0;
  expect_proper_rotation(fit_rigid_motion(source, mirrored_in_space, kUnitWeights).rotation);
}

TEST(RigidAlignment, AlignPiecesFitsEachPieceOnItsOwnAndLooseVerticesTakeTheReference) {
  const int loose = 10;
  const TestMesh mesh = with_loose_vertex(two_pieces(), loose);
  const MeshTopology topology = mesh.topology();
  ASSERT_EQ(topology.report().piece_count, 2);
  std::mt19937 random(17);
  const RigidMotion motions[2] = {random_motion(random, 4.0), random_motion(random, 4.0)};
  const Points reference = wobbled(mesh.positions);
  Points positions = reference;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const int piece = topology.vertex_piece()[v];
    positions.row(v) = piece < 0 ? Eigen::RowVector3d(7.0, 7.0, 7.0)
                                 : moved(reference.row(v), motions[piece]).row(0);
  }
  align_pieces(topology, positions, reference, kUnitWeights);
  EXPECT_LT(max_vertex_distance(positions, reference), 1e-12 * bounding_box_diagonal(reference));
}

TEST(RigidAlignment, AlignPiecesIgnoresReferenceVerticesOfZeroWeight) {
  const TestMesh mesh = mesh_families().front().mesh;
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(19);
  Points reference = mesh.positions;
  Eigen::VectorXd weights = Eigen::VectorXd::Ones(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); v += 4) {
    reference.row(v).array() += 3.0;  // a part of the reference the caller does not trust
    weights[v] = 0.0;
  }
  Points positions = moved(mesh.positions, random_motion(random, 2.0));
  align_pieces(topology, positions, reference, weights);
  EXPECT_LT(max_vertex_distance(positions, mesh.positions), 1e-12 * bounding_box_diagonal(mesh.positions));
}

TEST(RigidAlignment, AlignPiecesRejectsMismatchedSizesAndNegativeWeights) {
  const TestMesh mesh = icosphere(1);
  const MeshTopology topology = mesh.topology();
  Points positions = mesh.positions;
  const Points short_reference = mesh.positions.topRows(5);
  Eigen::VectorXd negative = Eigen::VectorXd::Ones(mesh.vertex_count());
  negative[3] = -1.0;
  EXPECT_THROW(align_pieces(topology, positions, short_reference, kUnitWeights), std::invalid_argument);
  EXPECT_THROW(align_pieces(topology, positions, mesh.positions, negative), std::invalid_argument);
  EXPECT_THROW(align_pieces(topology, positions, mesh.positions, Eigen::VectorXd::Ones(4)), std::invalid_argument);
  EXPECT_THROW(max_distance_after_alignment(positions, short_reference), std::invalid_argument);
}

TEST(RigidAlignment, MeanOfTwoRotationsIsTheSlerpBetweenThem) {
  std::mt19937 random(29);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d a = random_rotation(random), b = random_rotation(random);
    for (double t : {0.0, 0.2, 0.5, 0.9, 1.0}) {
      const Eigen::Matrix3d mean = mean_rotation({a, b}, Eigen::Vector2d(1.0 - t, t));
      const Eigen::Quaterniond slerp = Eigen::Quaterniond(a).slerp(t, Eigen::Quaterniond(b));
      expect_proper_rotation(mean);
      EXPECT_LT((mean - slerp.toRotationMatrix()).norm(), 1e-9) << "t = " << t;
    }
  }
}

TEST(RigidAlignment, MeanRotationOfAffineWeightsExtrapolatesAlongTheArc) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  auto turn = [&](double angle) { return Eigen::AngleAxisd(angle, axis).toRotationMatrix(); };
  // Weights -0.25, 0.75, 0.5 of turns by 0, 0.4 and 0.8 about one axis: the turn by their mean, 0.7.
  const Eigen::Matrix3d mean = mean_rotation({turn(0.0), turn(0.4), turn(0.8)}, Eigen::Vector3d(-0.25, 0.75, 0.5));
  EXPECT_LT((mean - turn(0.7)).norm(), 1e-12);
  EXPECT_LT((mean_rotation({turn(0.3)}, Eigen::VectorXd::Constant(1, 2.0)) - turn(0.3)).norm(), 1e-12);
}

TEST(RigidAlignment, MeanRotationRejectsMismatchedOrNonPositiveWeights) {
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  expect_invalid([&] { mean_rotation({}, Eigen::VectorXd()); }, {"at least one"});
  expect_invalid([&] { mean_rotation({identity}, Eigen::Vector2d(0.5, 0.5)); }, {"as many weights"});
  expect_invalid([&] { mean_rotation({identity, identity}, Eigen::Vector2d(0.5, -0.5)); }, {"positive"});
  expect_invalid([&] { mean_rotation({identity}, Eigen::VectorXd::Constant(1, std::nan(""))); }, {"finite"});
}

class AlignmentFamilyTest : public ::testing::TestWithParam<MeshFamily> {};

// Two keyframes of one family mesh: the rest pose and the same pose turned by `angle` about an axis
// through a point off the mesh (each piece turned and moved alike).
RowMatrix turned_pair(const Points& pose, double angle, const Eigen::Vector3d& axis) {
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  const Eigen::RowVector3d pivot(0.3, -1.2, 0.7);
  const Points turned = ((pose.rowwise() - pivot) * rotation.transpose()).rowwise() + pivot;
  return stack_poses({pose, turned});
}

TEST_P(AlignmentFamilyTest, PlacementOnKeyframesIsTheFitOntoAKeyframeAtItsWeights) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(31);
  const RowMatrix keys = stack_poses({mesh.positions, wobbled(mesh.positions)});
  for (int j = 0; j < 2; ++j) {
    const Eigen::Map<const Points> key(keys.row(j).data(), mesh.vertex_count(), 3);
    Points placed = moved(key, random_motion(random, 3.0)), fitted = placed;
    place_on_keyframes(topology, placed, keys, Eigen::Vector2d(j == 0, j == 1), kUnitWeights);
    align_pieces(topology, fitted, key, kUnitWeights);
    EXPECT_LT(max_vertex_distance(placed, fitted), 1e-10 * bounding_box_diagonal(key)) << "keyframe " << j;
    EXPECT_LT(max_vertex_distance(placed, key), 1e-10 * bounding_box_diagonal(key)) << "keyframe " << j;
  }
}

TEST_P(AlignmentFamilyTest, PlacementBetweenTurnedKeyframesTurnsEvenly) {
  // Between a pose and itself turned by 2.5 rad, a rigid body is placed turned by t 2.5 about the
  // same axis, each piece about its own centroid's path. The fit onto the vertex blend turns by
  // atan2(t sin 2.5, 1 - t + t cos 2.5) instead: slowly at first and fast halfway.
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const Eigen::Vector3d axis(0.2, 1.0, 0.4);
  const double angle = 2.5, diagonal = bounding_box_diagonal(mesh.positions);
  const RowMatrix keys = turned_pair(mesh.positions, angle, axis);
  std::mt19937 random(37);
  for (double t : {0.1, 0.25, 0.5, 0.8}) {
    Points placed = moved(mesh.positions, random_motion(random, 3.0));
    place_on_keyframes(topology, placed, keys, Eigen::Vector2d(1.0 - t, t), kUnitWeights);
    const Eigen::Map<const Points> start(keys.row(0).data(), mesh.vertex_count(), 3);
    Points expected = start;
    const Eigen::Matrix3d rotation = Eigen::AngleAxisd(t * angle, axis.normalized()).toRotationMatrix();
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      if (topology.vertex_piece()[v] < 0) expected.row(v) = (1.0 - t) * keys.row(0).segment<3>(3 * v) + t * keys.row(1).segment<3>(3 * v);
    }
    for (int piece = 0; piece < topology.report().piece_count; ++piece) {
      std::vector<int> rows;
      for (int v = 0; v < mesh.vertex_count(); ++v) if (topology.vertex_piece()[v] == piece) rows.push_back(v);
      Eigen::RowVector3d from = Eigen::RowVector3d::Zero(), to = Eigen::RowVector3d::Zero();
      for (int v : rows) {
        from += start.row(v) / rows.size();
        to += ((1.0 - t) * keys.row(0).segment<3>(3 * v) + t * keys.row(1).segment<3>(3 * v)) / rows.size();
      }
      for (int v : rows) expected.row(v) = (start.row(v) - from) * rotation.transpose() + to;
    }
    EXPECT_LT(max_vertex_distance(placed, expected), 1e-9 * diagonal) << "t = " << t;
  }
}

TEST(RigidAlignment, PlacementOnKeyframesRejectsMismatchedSizes) {
  const TestMesh mesh = icosphere(1);
  const MeshTopology topology = mesh.topology();
  Points positions = mesh.positions;
  const RowMatrix keys = stack_poses({mesh.positions, mesh.positions});
  expect_invalid([&] { place_on_keyframes(topology, positions, keys, Eigen::Vector3d(1, 0, 0), kUnitWeights); },
                 {"one blend weight per keyframe"});
  expect_invalid([&] { place_on_keyframes(topology, positions, keys.leftCols(6), Eigen::Vector2d(1, 0), kUnitWeights); },
                 {"keyframes of"});
  expect_invalid([&] { place_on_keyframes(topology, positions, keys, Eigen::Vector2d(1, -1), kUnitWeights); },
                 {"sum to a positive value"});
  expect_invalid([&] { place_on_keyframes(topology, positions, keys, Eigen::Vector2d(1, 0), -Eigen::VectorXd::Ones(mesh.vertex_count())); },
                 {"placement weights"});
}

TEST_P(AlignmentFamilyTest, MaxDistanceIsZeroForRigidCopiesOnly) {
  const Points& pose = GetParam().mesh.positions;
  const double diagonal = bounding_box_diagonal(pose);
  std::mt19937 random(23);
  EXPECT_LT(max_distance_after_alignment(moved(pose, random_motion(random, 10.0)), pose), 1e-12 * diagonal);
  EXPECT_GT(max_distance_after_alignment(jittered(pose, 1e-3 * diagonal, random), pose), 0.0);
  EXPECT_GT(max_distance_after_alignment(1.01 * pose, pose), 0.0);
  Points mirrored = pose;
  mirrored.col(1) *= -1.0;
  EXPECT_GT(max_distance_after_alignment(mirrored, pose), 1e-3 * diagonal) << "a mirror image is no rigid copy";
}

INSTANTIATE_TEST_SUITE_P(Families, AlignmentFamilyTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

TEST(RigidAlignment, BoundingBoxDiagonalOfAFlatGrid) {
  EXPECT_DOUBLE_EQ(bounding_box_diagonal(open_grid(3, 4).positions), 5.0);
  EXPECT_EQ(bounding_box_diagonal(Points(0, 3)), 0.0);
}

TEST(RigidAlignment, BoundingBoxDiagonalRefusesCoordinatesTooLargeToComputeWith) {
  Points points = open_grid(3, 4).positions;
  points(2, 0) = -1e160;
  expect_invalid([&] { bounding_box_diagonal(points); }, {"bounding_box_diagonal: points row 2", "too large"});
}

// Every fit refuses coordinates too large to compute with (their squares overflow), naming the argument
// and row, on the same grid that fits exactly at ordinary sizes.
TEST(RigidAlignment, FitsRefuseCoordinatesTooLargeToComputeWith) {
  const TestMesh mesh = open_grid(3, 4);
  const MeshTopology topology = mesh.topology();
  Points huge = mesh.positions;
  huge(5, 1) = 1e80;
  Points positions = mesh.positions;
  EXPECT_LT(max_distance_after_alignment(positions, mesh.positions), 1e-12);
  expect_invalid([&] { fit_rigid_motion(huge, mesh.positions, kUnitWeights); }, {"fit_rigid_motion: source row 5", "too large"});
  expect_invalid([&] { fit_rigid_motion(mesh.positions, huge, kUnitWeights); }, {"fit_rigid_motion: target row 5", "too large"});
  expect_invalid([&] { align_pieces(topology, positions, huge, kUnitWeights); }, {"align_pieces: reference row 5", "too large"});
  expect_invalid([&] { max_distance_after_alignment(huge, mesh.positions); }, {"max_distance_after_alignment: a row 5"});
  EXPECT_EQ(positions, mesh.positions) << "a refused alignment moved the positions";
}

}  // namespace
}  // namespace shape_manifold::test
