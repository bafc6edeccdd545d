#include "shape_manifold/rigid_alignment.h"

#include "expect_invalid.h"
#include "test_support.h"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <random>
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

class AlignmentFamilyTest : public ::testing::TestWithParam<MeshFamily> {};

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

}  // namespace
}  // namespace shape_manifold::test
