#include "manifold/feature_blend.h"

#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

namespace shape_manifold::test {
namespace {

// Two keyframes of a family: its pose squashed across x (most triangles thin) and its pose as given,
// with a third, jittered pose for blends of three.
struct ThinAndFat {
  MeshTopology topology;
  RowMatrix features;
};

ThinAndFat thin_and_fat(const TestMesh& mesh) {
  Points thin = mesh.positions;
  thin.rightCols(2) *= 0.05;
  std::mt19937 random(7);
  const Points jitter = jittered(mesh.positions, 0.05 * mean_edge_length(mesh.topology(), mesh.positions), random);
  MeshTopology topology = mesh.topology();
  RowMatrix features = pose_features(topology, stack_poses({thin, mesh.positions, jitter}));
  return {std::move(topology), std::move(features)};
}

// Least over triangles and corners of tangent length (semi-perimeter minus a side) of `lengths` over
// that of `reference` (a positive number where every triangle keeps that share of the reference's).
double least_tangent_share(const MeshTopology& topology, const Eigen::VectorXd& lengths, const Eigen::VectorXd& reference) {
  double least = 1e300;
  const auto& triangle_edges = topology.triangle_edges();
  for (Eigen::Index t = 0; t < triangle_edges.rows(); ++t) {
    double half = 0.0, half_reference = 0.0;
    for (int k = 0; k < 3; ++k) half += 0.5 * lengths[triangle_edges(t, k)], half_reference += 0.5 * reference[triangle_edges(t, k)];
    for (int k = 0; k < 3; ++k) {
      const int e = triangle_edges(t, k);
      least = std::min(least, (half - lengths[e]) / (half_reference - reference[e]));
    }
  }
  return least;
}

class FeatureBlendTest : public ::testing::TestWithParam<MeshFamily> {};

TEST_P(FeatureBlendTest, ConvexBlendsAreTheLinearBlend) {
  const ThinAndFat set = thin_and_fat(GetParam().mesh);
  const detail::FeatureBlend blend(set.topology, set.features);
  for (const Eigen::Vector3d& weights : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.2, 0.5, 0.3), Eigen::Vector3d(0, 0.4, 0.6)}) {
    EXPECT_EQ(blend.blend(weights), Eigen::VectorXd(set.features.transpose() * weights));
  }
}

TEST_P(FeatureBlendTest, ExtrapolationPastAThinKeyKeepsEveryTriangle) {
  // Weights (1 + t, -t, 0) run from the thin pose away from the fat one: linearly, triangles flip.
  const ThinAndFat set = thin_and_fat(GetParam().mesh);
  const detail::FeatureBlend blend(set.topology, set.features);
  const Eigen::Index E = set.features.cols() / 2;
  const Eigen::VectorXd thin_lengths = set.features.row(0).tail(E).transpose();
  for (double t : {0.05, 0.2, 1.0, 10.0}) {
    const Eigen::Vector3d weights(1.0 + t, -t, 0.0);
    const Eigen::VectorXd linear = set.features.transpose() * weights;
    const Eigen::VectorXd blended = blend.blend(weights);
    ASSERT_LT(least_tangent_share(set.topology, linear.tail(E), thin_lengths), 0.0) << "t " << t;
    EXPECT_GE(least_tangent_share(set.topology, blended.tail(E), thin_lengths), 0.49) << "t " << t;
  }
}

TEST_P(FeatureBlendTest, BlendsThatKeepEveryTriangleAreLinear) {
  // A small step past the fat pose, away from the thin one, thickens the thin-in-key triangles.
  const ThinAndFat set = thin_and_fat(GetParam().mesh);
  const detail::FeatureBlend blend(set.topology, set.features);
  const Eigen::Vector3d weights(-0.05, 1.05, 0.0);
  EXPECT_LE((blend.blend(weights) - set.features.transpose() * weights).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_P(FeatureBlendTest, TheBlendIsContinuousInTheWeights) {
  // Largest |f(t + h) - f(t)| / h along weights (1 + t, -t, 0), t in [0, 0.1], where the pull sets in:
  // it settles as h halves for a Lipschitz map and doubles at a jump.
  const ThinAndFat set = thin_and_fat(GetParam().mesh);
  const detail::FeatureBlend blend(set.topology, set.features);
  auto largest_slope = [&](int steps) {
    const double h = 0.1 / steps;
    double largest = 0.0;
    Eigen::VectorXd previous = blend.blend(Eigen::Vector3d(1.0, 0.0, 0.0));
    for (int i = 1; i <= steps; ++i) {
      const Eigen::VectorXd next = blend.blend(Eigen::Vector3d(1.0 + i * h, -i * h, 0.0));
      largest = std::max(largest, (next - previous).cwiseAbs().maxCoeff() / h);
      previous = next;
    }
    return largest;
  };
  const double coarse = largest_slope(200), fine = largest_slope(400);
  EXPECT_GT(coarse, 0.0);
  EXPECT_LT(fine / coarse, 1.1);
}

TEST_P(FeatureBlendTest, TheBlendIsSmoothBetweenKinks) {
  // Largest |f(t + h) - 2 f(t) + f(t - h)| along weights (1 + t, -0.8 t, -0.2 t), t in [0.05, 0.1] past
  // the onset: it falls as h^2 where the blend is smooth and as h at a kink (where a share reaches a
  // bound: by 2 to 8 times for h / 4, with where the kink falls between samples); shares short of
  // the optimum (a solver that stops early) leave it where it is.
  const ThinAndFat set = thin_and_fat(GetParam().mesh);
  const detail::FeatureBlend blend(set.topology, set.features);
  auto largest_second_difference = [&](int steps) {
    const double h = 0.05 / steps;
    auto at = [&](int i) { const double t = 0.05 + i * h; return blend.blend(Eigen::Vector3d(1.0 + t, -0.8 * t, -0.2 * t)); };
    double largest = 0.0;
    Eigen::VectorXd before = at(0), here = at(1);
    for (int i = 2; i <= steps; ++i) {
      const Eigen::VectorXd after = at(i);
      largest = std::max(largest, (after - 2.0 * here + before).cwiseAbs().maxCoeff());
      before = here;
      here = after;
    }
    return largest;
  };
  const double coarse = largest_second_difference(100), fine = largest_second_difference(400);
  EXPECT_GT(coarse, 0.0);
  EXPECT_LE(fine / coarse, 0.5) << "coarse " << coarse << " fine " << fine;
}

INSTANTIATE_TEST_SUITE_P(Families, FeatureBlendTest, ::testing::ValuesIn(mesh_families()),
                         param_name<MeshFamily>);

}  // namespace
}  // namespace shape_manifold::test
