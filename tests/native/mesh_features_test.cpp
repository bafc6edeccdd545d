#include "shape_manifold/mesh_features.h"

#include "expect_invalid.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace shape_manifold::test {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

Eigen::VectorXd angles_of(const MeshTopology& topology, const Points& positions) {
  return mesh_features(topology, positions).head(topology.edge_count());
}

Eigen::Vector3d unit_normal(const MeshTopology& topology, const Points& x, int t) {
  const auto& tri = topology.triangles();
  const Eigen::Vector3d a = x.row(tri(t, 0)), b = x.row(tri(t, 1)), c = x.row(tri(t, 2));
  return (b - a).cross(c - a).normalized();
}

class FeatureFamilyTest : public ::testing::TestWithParam<MeshFamily> {};

TEST_P(FeatureFamilyTest, LengthsAreTheDistancesBetweenEdgeEndpoints) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const Eigen::VectorXd features = mesh_features(topology, mesh.positions);
  const int E = topology.edge_count();
  ASSERT_EQ(features.size(), 2 * E);
  for (int e = 0; e < E; ++e) {
    const Eigen::Vector3d d = mesh.positions.row(topology.edges()(e, 1)) - mesh.positions.row(topology.edges()(e, 0));
    EXPECT_NEAR(features[E + e], std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z()), 1e-14) << "edge " << e;
  }
}

TEST_P(FeatureFamilyTest, AngleTurnsTheFirstNormalIntoTheSecondAboutTheEdge) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const Eigen::VectorXd angles = angles_of(topology, mesh.positions);
  for (int e = 0; e < topology.edge_count(); ++e) {
    EXPECT_EQ(angles[e], dihedral_angle(topology, mesh.positions, e)) << "edge " << e;
    if (topology.edge_kinds()[e] != EdgeKind::Interior) {
      EXPECT_EQ(angles[e], 0.0) << "edge " << e << " has no angle";
      continue;
    }
    const Eigen::Vector3d axis =
        (mesh.positions.row(topology.edges()(e, 1)) - mesh.positions.row(topology.edges()(e, 0))).normalized();
    const Eigen::Vector3d n1 = unit_normal(topology, mesh.positions, topology.edge_triangles()(e, 0));
    const Eigen::Vector3d n2 = unit_normal(topology, mesh.positions, topology.edge_triangles()(e, 1));
    EXPECT_LT((Eigen::AngleAxisd(angles[e], axis) * n1 - n2).norm(), 1e-12) << "edge " << e;
  }
}

TEST_P(FeatureFamilyTest, RigidMotionAndUniformScalingKeepAnglesAndScaleLengths) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const int E = topology.edge_count();
  std::mt19937 random(7);
  const double scale = 2.7;
  const Eigen::VectorXd original = mesh_features(topology, mesh.positions);
  const Eigen::VectorXd transformed = mesh_features(topology, scale * moved(mesh.positions, random_motion(random, 5.0)));
  EXPECT_LT((transformed.head(E) - original.head(E)).cwiseAbs().maxCoeff(), 1e-11);
  EXPECT_LT((transformed.tail(E) - scale * original.tail(E)).cwiseAbs().maxCoeff(), 1e-12 * scale * original.tail(E).maxCoeff());
}

TEST_P(FeatureFamilyTest, MirroringNegatesEveryAngle) {
  const TestMesh& mesh = GetParam().mesh;
  const MeshTopology topology = mesh.topology();
  const int E = topology.edge_count();
  Points mirrored = mesh.positions;
  mirrored.col(0) *= -1.0;
  const Eigen::VectorXd original = mesh_features(topology, mesh.positions);
  const Eigen::VectorXd reflected = mesh_features(topology, mirrored);
  EXPECT_LT((reflected.head(E) + original.head(E)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((reflected.tail(E) - original.tail(E)).cwiseAbs().maxCoeff(), 1e-13);
}

INSTANTIATE_TEST_SUITE_P(Families, FeatureFamilyTest, ::testing::ValuesIn(mesh_families()), param_name<MeshFamily>);

TEST(MeshFeatures, FlatGridsHaveZeroAngles) {
  for (const TestMesh& mesh : {open_grid(5, 4), quad_grid(5, 4)}) {
    const MeshTopology topology = mesh.topology();
    EXPECT_EQ(angles_of(topology, mesh.positions).cwiseAbs().maxCoeff(), 0.0);
  }
}

// Unit cube of six outward quads; vertex (x, y, z) in {0, 1}^3 has index x + 2y + 4z.
TestMesh unit_cube() {
  TestMesh cube;
  cube.positions.resize(8, 3);
  for (int v = 0; v < 8; ++v) cube.positions.row(v) << (v & 1), ((v >> 1) & 1), ((v >> 2) & 1);
  cube.corners = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
  cube.sizes = {4, 4, 4, 4, 4, 4};
  return cube;
}

double signed_volume(const MeshTopology& topology, const Points& x) {
  double volume = 0.0;
  for (int t = 0; t < topology.triangle_count(); ++t) {
    const auto& tri = topology.triangles();
    volume += Eigen::Vector3d(x.row(tri(t, 0))).dot(Eigen::Vector3d(x.row(tri(t, 1))).cross(Eigen::Vector3d(x.row(tri(t, 2))))) / 6.0;
  }
  return volume;
}

TEST(MeshFeatures, CubeEdgesArePlusHalfPiAndFaceDiagonalsFlat) {
  const TestMesh cube = unit_cube();
  const MeshTopology topology = cube.topology();
  ASSERT_NEAR(signed_volume(topology, cube.positions), 1.0, 1e-15) << "the cube's faces must wind outwards";
  const Eigen::VectorXd angles = angles_of(topology, cube.positions);
  for (int e = 0; e < topology.edge_count(); ++e) {
    const bool between_faces = topology.triangle_polygon()[topology.edge_triangles()(e, 0)] !=
                               topology.triangle_polygon()[topology.edge_triangles()(e, 1)];
    EXPECT_NEAR(angles[e], between_faces ? M_PI / 2 : 0.0, 1e-15) << "edge " << e;
  }
}

TEST(MeshFeatures, ConvexSphereEdgesArePositiveAndTurnNegativeWhenFacesPointInwards) {
  const TestMesh sphere = icosphere(2);
  int reversed = 0;
  const TestMesh inward = with_flipped_faces(sphere, 1, &reversed);
  ASSERT_EQ(reversed, static_cast<int>(sphere.sizes.size()));
  const MeshTopology outward_topology = sphere.topology(), inward_topology = inward.topology();
  const Eigen::VectorXd outward_angles = angles_of(outward_topology, sphere.positions);
  const Eigen::VectorXd inward_angles = angles_of(inward_topology, sphere.positions);
  EXPECT_GT(outward_angles.minCoeff(), 0.0);
  EXPECT_LT((outward_angles + inward_angles).cwiseAbs().maxCoeff(), 1e-13) << "same edges, opposite normals";
}

// Two triangles on the edge (0,0,0) -> (1,0,0): (0, 1, c) with normal +z, and (1, 0, d) whose far
// vertex d is lifted by `fold` from the flat position towards +z, the side the normals point to.
Points hinge(double fold) {
  Points x(4, 3);
  x << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -std::cos(fold), std::sin(fold);
  return x;
}

MeshTopology hinge_topology() {
  Triangles triangles(2, 3);
  triangles << 0, 1, 2, 1, 0, 3;
  return MeshTopology::from_triangles(4, triangles);
}

TEST(MeshFeatures, HingeFoldedTowardsItsNormalsIsConcaveAndItsMirrorConvex) {
  const MeshTopology topology = hinge_topology();
  ASSERT_EQ(topology.interior_edges().size(), 1u);
  const int e = topology.interior_edges()[0];
  for (double fold = -3.1; fold <= 3.1; fold += 0.2) {
    Points mirrored = hinge(fold);
    mirrored.col(2) *= -1.0;  // lifted away from the normals instead
    EXPECT_NEAR(dihedral_angle(topology, hinge(fold), e), -fold, 1e-13) << "fold " << fold;
    EXPECT_NEAR(dihedral_angle(topology, mirrored, e), fold, 1e-13) << "fold " << fold;
  }
}

TEST(MeshFeatures, PoseFeaturesKeepAnglesNearPlusAndMinusPiOnOneShortArc) {
  const MeshTopology topology = hinge_topology();
  const int e = topology.interior_edges()[0];
  const std::vector<Points> poses = {hinge(M_PI - 0.05), hinge(-M_PI + 0.1), hinge(M_PI - 0.2)};
  const RowMatrix features = pose_features(topology, stack_poses(poses));
  for (std::size_t j = 0; j < poses.size(); ++j) {
    const Eigen::VectorXd single = mesh_features(topology, poses[j]);
    EXPECT_NEAR(std::remainder(features(j, e) - single[e], kTwoPi), 0.0, 1e-12) << "pose " << j;
    EXPECT_EQ((features.row(j).tail(topology.edge_count()) - single.tail(topology.edge_count()).transpose()).cwiseAbs().maxCoeff(), 0.0);
  }
  const Eigen::VectorXd column = features.col(e);
  EXPECT_LT(column.maxCoeff() - column.minCoeff(), M_PI);
  EXPECT_NEAR(column.maxCoeff() - column.minCoeff(), 0.3, 1e-12) << "the arc from pi - 0.1 (that is -pi - 0.1) to -(pi - 0.2)";
}

// Length of the shortest arc of the circle that holds all `values`, by trying every value as its start.
double shortest_arc_by_brute_force(const Eigen::VectorXd& values) {
  double best = kTwoPi;
  for (double start : values) {
    double span = 0.0;
    for (double v : values) span = std::max(span, std::fmod(std::fmod(v - start, kTwoPi) + kTwoPi, kTwoPi));
    best = std::min(best, span);
  }
  return best;
}

// The documented result of unwrapping: same angles mod 2 pi, on the shortest arc, centred in (-pi, pi].
// Reports the number of columns that break each rule and the first of them, not every column.
// Each column of `unwrapped` is its `original` column plus multiples of 2 pi, on the shortest arc holding
// the values or one no longer than `longest_other` or, if `fold_free` allows it, the arc that does not pass
// +-pi, with the arc's middle in (-pi, pi].
void expect_unwrapped(const RowMatrix& original, const RowMatrix& unwrapped, double longest_other = 0.0,
                      bool fold_free = false) {
  struct Rule {
    const char* name;
    int broken = 0;
    Eigen::Index first = -1;
    void check(bool holds, Eigen::Index column) {
      if (!holds && broken++ == 0) first = column;
    }
  } congruent{"congruent mod 2 pi"}, shortest{"on the shortest arc or another one allowed"},
      centred{"arc middle in (-pi, pi]"};
  for (Eigen::Index c = 0; c < original.cols(); ++c) {
    const Eigen::VectorXd column = unwrapped.col(c);
    double drift = 0.0;
    for (Eigen::Index i = 0; i < original.rows(); ++i) {
      drift = std::max(drift, std::abs(std::remainder(column[i] - original(i, c), kTwoPi)));
    }
    const double spread = column.maxCoeff() - column.minCoeff();
    const double middle = 0.5 * (column.maxCoeff() + column.minCoeff());
    congruent.check(drift < 1e-9, c);
    const double least = shortest_arc_by_brute_force(original.col(c));
    const bool passes_no_fold = column.cwiseAbs().maxCoeff() <= M_PI + 1e-9;
    shortest.check(std::abs(spread - least) < 1e-9 || (spread > least && spread < longest_other + 1e-9) ||
                       (fold_free && passes_no_fold),
                   c);
    centred.check(middle > -M_PI - 1e-9 && middle <= M_PI + 1e-9, c);
  }
  for (const Rule& rule : {congruent, shortest, centred}) {
    EXPECT_EQ(rule.broken, 0) << rule.name << ": broken in " << rule.broken << " of " << original.cols()
                              << " columns, first column " << rule.first << " (input "
                              << (rule.first >= 0 ? original.col(rule.first).transpose() : Eigen::RowVectorXd())
                              << ", output "
                              << (rule.first >= 0 ? unwrapped.col(rule.first).transpose() : Eigen::RowVectorXd())
                              << ")";
  }
}

TEST(MeshFeatures, UnwrappingPutsRandomAnglesOnTheirShortestArc) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> anywhere(-M_PI, M_PI), near(-0.4, 0.4);
  std::uniform_int_distribution<int> turns(-3, 3);
  for (int rows : {1, 2, 3, 5, 8}) {
    RowMatrix angles(rows, 300);
    for (Eigen::Index c = 0; c < angles.cols(); ++c) {
      // A third anywhere, a third clustered across +-pi, a third clustered around a random angle.
      const double centre = c % 3 == 1 ? M_PI : anywhere(random);
      for (int i = 0; i < rows; ++i) {
        const double value = c % 3 == 0 ? anywhere(random) : centre + near(random);
        angles(i, c) = value + kTwoPi * turns(random);  // any representative, not only (-pi, pi]
      }
    }
    RowMatrix unwrapped = angles;
    unwrap_angles_across_rows(unwrapped);
    SCOPED_TRACE(testing::Message() << rows << " rows");
    expect_unwrapped(angles, unwrapped);
  }
}

// Random angle columns, each clustered or spread or across +-pi, in any representative.
RowMatrix random_angle_columns(int rows, Eigen::Index columns, std::mt19937& random) {
  std::uniform_real_distribution<double> anywhere(-M_PI, M_PI);
  std::uniform_int_distribution<int> turns(-3, 3);
  RowMatrix angles(rows, columns);
  for (Eigen::Index c = 0; c < columns; ++c) {
    const double centre = c % 2 == 0 ? M_PI : anywhere(random), spread = c % 3 == 0 ? M_PI : 1.6;
    std::uniform_real_distribution<double> near(-spread, spread);
    for (int i = 0; i < rows; ++i) angles(i, c) = centre + near(random) + kTwoPi * turns(random);
  }
  return angles;
}

// Symmetric neighbour lists of a random graph over `columns` columns.
std::vector<std::vector<int>> random_neighbours(int columns, std::mt19937& random) {
  std::vector<std::vector<int>> neighbours(columns);
  std::uniform_int_distribution<int> pick(0, columns - 1);
  for (int k = 0; k < 3 * columns; ++k) {
    const int a = pick(random), b = pick(random);
    if (a == b || std::find(neighbours[a].begin(), neighbours[a].end(), b) != neighbours[a].end()) continue;
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
  return neighbours;
}

// Sum over neighbour pairs of the squared differences of their centred columns.
double total_disagreement(const RowMatrix& angles, const std::vector<std::vector<int>>& neighbours) {
  double sum = 0.0;
  for (std::size_t c = 0; c < neighbours.size(); ++c) {
    const Eigen::ArrayXd a = angles.col(c).array() - angles.col(c).mean();
    for (int d : neighbours[c]) sum += (a - (angles.col(d).array() - angles.col(d).mean())).square().sum();
  }
  return 0.5 * sum;
}

TEST(MeshFeatures, ConsistentUnwrappingStaysWithinAHalfTurnAndAgreesBetterWithNeighbours) {
  std::mt19937 random(5);
  for (int rows : {1, 2, 3, 6}) {
    const RowMatrix angles = random_angle_columns(rows, 200, random);
    const std::vector<std::vector<int>> neighbours = random_neighbours(200, random);
    RowMatrix shortest = angles, consistent = angles;
    unwrap_angles_across_rows(shortest);
    unwrap_angles_consistently(consistent, neighbours);
    SCOPED_TRACE(testing::Message() << rows << " rows");
    expect_unwrapped(angles, consistent, M_PI + kUnwrappingTolerance, true);
    EXPECT_LE(total_disagreement(consistent, neighbours), total_disagreement(shortest, neighbours) + 1e-9);
    RowMatrix alone = angles;
    unwrap_angles_consistently(alone, std::vector<std::vector<int>>(200));
    EXPECT_EQ(alone, shortest) << "without neighbours every column keeps its shortest arc";
    RowMatrix strict = angles;
    unwrap_angles_consistently(strict, neighbours, 0.0);
    SCOPED_TRACE("with no tolerance every column keeps its shortest arc or the one that does not pass +-pi");
    expect_unwrapped(angles, strict, 0.0, true);
  }
}

// Neighbour lists of a crease of `crease` edges in a row (columns 0 .. crease - 1) with one edge across
// it at each end (columns crease and crease + 1).
std::vector<std::vector<int>> crease_neighbours(int crease) {
  std::vector<std::vector<int>> neighbours(crease + 2);
  auto join = [&](int a, int b) {
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  };
  for (int c = 0; c + 1 < crease; ++c) join(c, c + 1);
  join(0, crease);
  join(crease - 1, crease + 1);
  return neighbours;
}

TEST(MeshFeatures, ConsistentUnwrappingTurnsEveryEdgeOfAFoldThroughPiTheSameWay) {
  // A crease of 6 edges, closed shut (angles just short of +-pi, signs alternating as in a mesh whose
  // two sides touch) in pose 0 and flat in pose 1; the edges across it at both ends open from 2.0 to
  // 0.5, so the fold opens by decreasing angles. Each crease edge alone is a coin toss: its two arcs
  // differ by 0.08.
  const int crease = 6;
  RowMatrix angles(2, crease + 2);
  for (int c = 0; c < crease; ++c) angles.col(c) << (c % 2 == 0 ? 3.1 : -3.1), 0.0;
  angles.col(crease) << 2.0, 0.5;
  angles.col(crease + 1) << 2.0, 0.5;
  const std::vector<std::vector<int>> neighbours = crease_neighbours(crease);
  RowMatrix shortest = angles;
  unwrap_angles_across_rows(shortest);
  EXPECT_LT(shortest(1, 0) - shortest(0, 0), 0.0);
  EXPECT_GT(shortest(1, 1) - shortest(0, 1), 0.0) << "the shortest arcs open neighbouring crease edges both ways";
  unwrap_angles_consistently(angles, neighbours);
  for (int c = 0; c < crease + 2; ++c) {
    EXPECT_LT(angles(1, c) - angles(0, c), 0.0) << "edge " << c << " opens the other way: " << angles.col(c).transpose();
  }
}

TEST(MeshFeatures, ConsistentUnwrappingOpensACreaseThatFoldsBothWaysThroughFlatAsItsBandDoes) {
  // A band of 6 crease edges that folds by 2.6 one way in pose 1 and the other way in pose 2 (flat in
  // pose 0), its two border edges by 1.2. The crease's shortest arc, 2 pi - 2.6, passes +-pi, longer
  // than a half turn and the tolerance: alone, each crease edge would turn from one fold to the other
  // through +-pi, where its triangles lie on each other, while the border opens through flat.
  const int crease = 6;
  RowMatrix angles(3, crease + 2);
  for (int c = 0; c < crease; ++c) angles.col(c) << 0.01 * c, 2.6 - 0.01 * c, -2.6 + 0.01 * c;
  angles.col(crease) << 0.0, 1.2, -1.2;
  angles.col(crease + 1) << 0.0, 1.1, -1.3;
  const std::vector<std::vector<int>> neighbours = crease_neighbours(crease);
  RowMatrix shortest = angles;
  unwrap_angles_across_rows(shortest);
  ASSERT_GT(shortest.leftCols(crease).cwiseAbs().maxCoeff(), M_PI) << "the shortest arcs pass +-pi";
  RowMatrix consistent = angles;
  unwrap_angles_consistently(consistent, neighbours);
  EXPECT_EQ(consistent, angles) << "every edge keeps its angles in [-pi, pi]: the crease opens through flat";
  expect_unwrapped(angles, consistent, M_PI + kUnwrappingTolerance, true);
}

TEST(MeshFeatures, ConsistentUnwrappingRejectsBadNeighbourLists) {
  RowMatrix angles = RowMatrix::Zero(2, 3);
  using Lists = std::vector<std::vector<int>>;
  expect_invalid([&] { unwrap_angles_consistently(angles, Lists(2)); }, {"one neighbour list per angle column"});
  expect_invalid([&] { unwrap_angles_consistently(angles, Lists{{1}, {}, {}}); }, {"does not list it back"});
  expect_invalid([&] { unwrap_angles_consistently(angles, Lists{{0}, {}, {}}); }, {"not another column"});
  expect_invalid([&] { unwrap_angles_consistently(angles, Lists{{3}, {}, {}}); }, {"not another column"});
  expect_invalid([&] { unwrap_angles_consistently(angles, Lists(3), -1.0); }, {"tolerance"});
  expect_invalid([&] { unwrap_angles_consistently(angles, Lists(3), std::nan("")); }, {"tolerance"});
}

TEST(MeshFeatures, PoseFeaturesOfTheLionPutEveryEdgeOnItsShortestArcWithinAHalfTurnOrThroughFlat) {
  SKIP_WITHOUT_DATASET("lion-poses");
  const PoseSet lion = load_pose_set("lion-poses");
  const MeshTopology topology = lion.topology();
  const int E = topology.edge_count();
  const RowMatrix features = pose_features(topology, stack_poses(lion.poses));
  RowMatrix raw(lion.poses.size(), E);
  for (std::size_t j = 0; j < lion.poses.size(); ++j) raw.row(j) = angles_of(topology, lion.poses[j]).transpose();
  expect_unwrapped(raw, features.leftCols(E), M_PI + kUnwrappingTolerance, true);
}

TEST(MeshFeatures, RejectsWrongSizesAndNonFiniteCoordinates) {
  const TestMesh sphere = icosphere(1);
  const MeshTopology topology = sphere.topology();
  const RowMatrix poses = stack_poses({sphere.positions, sphere.positions});
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  Points with_nan = sphere.positions, with_inf = sphere.positions;
  with_nan(3, 1) = nan;
  with_inf(5, 2) = -inf;
  EXPECT_THROW(mesh_features(topology, sphere.positions.topRows(10)), std::invalid_argument);
  EXPECT_THROW(mesh_features(topology, with_nan), std::invalid_argument);
  EXPECT_THROW(mesh_features(topology, with_inf), std::invalid_argument);
  EXPECT_THROW(pose_features(topology, poses.topRows(0)), std::invalid_argument);
  EXPECT_THROW(pose_features(topology, poses.leftCols(poses.cols() - 3)), std::invalid_argument);
  RowMatrix bad_second = poses;
  bad_second(1, 7) = inf;
  try {
    pose_features(topology, bad_second);
    ADD_FAILURE() << "pose_features accepted an infinite coordinate";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("pose 1"), std::string::npos) << error.what();
  }
  EXPECT_THROW(require_finite(bad_second, "poses"), std::invalid_argument);
  EXPECT_NO_THROW(require_finite(poses, "poses"));
}

TEST(MeshFeatures, RefusesCoordinatesTooLargeToComputeWithNamingTheRow) {
  const TestMesh sphere = icosphere(1);
  const MeshTopology topology = sphere.topology();
  for (double huge : {1e80, 1e160, -3.4e38}) {
    Points positions = sphere.positions;
    positions(6, 2) = huge;
    expect_invalid([&] { mesh_features(topology, positions); }, {"positions row 6", "too large to compute with"});
    expect_invalid([&] { dihedral_angle(topology, positions, 0); }, {"positions row 6", "too large to compute with"});
    const RowMatrix poses = stack_poses({sphere.positions, positions});
    expect_invalid([&] { pose_features(topology, poses); }, {"pose 1 positions row 6", "too large to compute with"});
  }
}

TEST(MeshFeatures, AnglesAreTheSameAtTheLargestAndTinyScales) {
  const TestMesh sphere = icosphere(1);
  const MeshTopology topology = sphere.topology();
  const Points positions = wobbled(sphere.positions);
  const Eigen::VectorXd unit = mesh_features(topology, positions);
  const int E = topology.edge_count();
  for (double scale : {kLargestCoordinate / 2.0, 1e-200}) {
    const Eigen::VectorXd scaled = mesh_features(topology, positions * scale);
    ASSERT_TRUE(scaled.allFinite()) << scale;
    EXPECT_LT((scaled.head(E) - unit.head(E)).cwiseAbs().maxCoeff(), 1e-12) << scale;
    EXPECT_LT((scaled.tail(E) / scale - unit.tail(E)).cwiseAbs().maxCoeff(), 1e-12) << scale;
  }
}

}  // namespace
}  // namespace shape_manifold::test
