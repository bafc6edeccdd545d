#include "shape_manifold/shape_layout.h"

#include <Eigen/QR>
#include "expect_invalid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace shape_manifold {
namespace {

using test::expect_invalid;

const LayoutMethod kMethods[] = {LayoutMethod::LLE, LayoutMethod::Isomap, LayoutMethod::LTSA};

std::string method_name(const ::testing::TestParamInfo<LayoutMethod>& info) {
  switch (info.param) {
    case LayoutMethod::LLE: return "LLE";
    case LayoutMethod::Isomap: return "Isomap";
    case LayoutMethod::LTSA: return "LTSA";
  }
  return "unknown";
}

LayoutOptions options_for(LayoutMethod method, int neighbours = 0) {
  LayoutOptions options;
  options.method = method;
  options.neighbours = neighbours;
  return options;
}

RowMatrix gaussian(int rows, int cols, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  RowMatrix values(rows, cols);
  for (Eigen::Index i = 0; i < values.size(); ++i) values.data()[i] = normal(random);
  return values;
}

Eigen::MatrixXd random_orthogonal(int d, unsigned seed) {
  return Eigen::HouseholderQR<Eigen::MatrixXd>(Eigen::MatrixXd(gaussian(d, d, seed))).householderQ();
}

/// The rows of `low` (n x m) moved isometrically into R^d, d >= m: a random rotation of (low, 0).
RowMatrix embedded(const RowMatrix& low, int d, unsigned seed) {
  return low * random_orthogonal(d, seed).topRows(low.cols());
}

/// `count` parameters in [0, 1], jittered off an even spacing, increasing.
std::vector<double> jittered_parameters(int count, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  std::vector<double> t(count);
  for (int i = 0; i < count; ++i) t[i] = (i + jitter(random)) / (count - 1);
  return t;
}

/// A shuffled sample of a helix arc in R^40; rank[i] is sample i's place along the arc.
struct CurveSample {
  RowMatrix features;
  std::vector<int> rank;
};

CurveSample helix_sample(int count, unsigned seed) {
  const std::vector<double> t = jittered_parameters(count, seed);
  std::vector<int> rank(count);
  std::iota(rank.begin(), rank.end(), 0);
  std::shuffle(rank.begin(), rank.end(), std::mt19937(seed + 1));
  RowMatrix curve(count, 3);
  for (int i = 0; i < count; ++i) {
    const double s = 2.0 * t[rank[i]];
    curve.row(i) << std::cos(s), std::sin(s), 0.5 * s;
  }
  return {embedded(curve, 40, seed + 2), rank};
}

/// Index of the point of `layout` nearest to point i.
int nearest_in_layout(const Points2& layout, int i) {
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int j = 0; j < layout.rows(); ++j) {
    const double distance = (layout.row(i) - layout.row(j)).norm();
    if (j != i && distance < best_distance) {
      best = j;
      best_distance = distance;
    }
  }
  return best;
}

Eigen::MatrixXd layout_distances(const Points2& layout) {
  const Eigen::Index n = layout.rows();
  Eigen::MatrixXd distances(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) distances(i, j) = (layout.row(i) - layout.row(j)).norm();
  }
  return distances;
}

/// Expects the pairwise distances of `layout` to be those of `points` (any dimension) up to one factor.
void expect_similar_distances(const Points2& layout, const RowMatrix& points, double tolerance) {
  Eigen::MatrixXd expected(points.rows(), points.rows());
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    for (Eigen::Index j = 0; j < points.rows(); ++j) expected(i, j) = (points.row(i) - points.row(j)).norm();
  }
  const Eigen::MatrixXd actual = layout_distances(layout);
  EXPECT_LT((actual / actual.norm() - expected / expected.norm()).cwiseAbs().maxCoeff(), tolerance);
}

/// The normalisation compute_layout() documents.
void expect_normalised(const Points2& layout) {
  ASSERT_TRUE(layout.allFinite());
  const Eigen::RowVector2d mean = layout.colwise().mean();
  EXPECT_LT(mean.norm(), 1e-12);
  const Eigen::Matrix2d covariance = layout.transpose() * layout / static_cast<double>(layout.rows());
  EXPECT_NEAR(covariance.trace(), 1.0, 1e-12) << "RMS distance from the origin";
  EXPECT_NEAR(covariance(0, 1), 0.0, 1e-9) << "x is a principal axis";
  EXPECT_GE(covariance(0, 0), covariance(1, 1) - 1e-9) << "x is the major axis";
  EXPECT_LE(layout(0, 0), 0.0) << "keyframe 0 has x <= 0";
  for (Eigen::Index i = 0; i < layout.rows(); ++i) {
    if (std::abs(layout(i, 1)) > 1e-9) {
      EXPECT_GT(layout(i, 1), 0.0) << "the first point off the x axis, " << i << ", has y > 0";
      break;
    }
  }
}

class LayoutMethodTest : public ::testing::TestWithParam<LayoutMethod> {};

TEST_P(LayoutMethodTest, GivesAFiniteNormalisedLayoutOfEveryKeyframe) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const RowMatrix features = gaussian(6 + 2 * static_cast<int>(seed), 30, seed);
    const Points2 layout = compute_layout(features, options_for(GetParam()));
    ASSERT_EQ(layout.rows(), features.rows());
    expect_normalised(layout);
  }
}

TEST_P(LayoutMethodTest, IsInvariantUnderRotationTranslationAndUniformScalingOfTheFeatureSpace) {
  const CurveSample curve = helix_sample(11, 7);
  for (const RowMatrix& features : {gaussian(9, 30, 3), curve.features}) {
    const Points2 layout = compute_layout(features, options_for(GetParam()));
    const RowMatrix rotated = features * random_orthogonal(static_cast<int>(features.cols()), 11);
    const RowMatrix moved = (3.7 * rotated).rowwise() + gaussian(1, static_cast<int>(features.cols()), 12).row(0);
    EXPECT_LT((compute_layout(moved, options_for(GetParam())) - layout).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST_P(LayoutMethodTest, IsBitIdenticalWhenRepeated) {
  const RowMatrix features = gaussian(12, 25, 5);
  const Points2 first = compute_layout(features, options_for(GetParam()));
  EXPECT_TRUE(compute_layout(features, options_for(GetParam())) == first);
}

TEST_P(LayoutMethodTest, KeepsNeighboursAlongACurveNeighbours) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const CurveSample curve = helix_sample(12, seed);
    const Points2 layout = compute_layout(curve.features, options_for(GetParam()));
    for (int i = 0; i < layout.rows(); ++i) {
      const int j = nearest_in_layout(layout, i);
      EXPECT_EQ(std::abs(curve.rank[i] - curve.rank[j]), 1)
          << "seed " << seed << ": the layout's nearest neighbour of sample " << i << " (place " << curve.rank[i]
          << ") is sample " << j << " (place " << curve.rank[j] << ")";
    }
  }
}

TEST_P(LayoutMethodTest, ThreeKeyframesGiveTheTriangleOfTheirDistances) {
  // Three centred, whitened points always form an equilateral triangle, so n = 3 falls back to MDS.
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const RowMatrix features = gaussian(3, 20, seed);
    const Points2 layout = compute_layout(features, options_for(GetParam()));
    expect_normalised(layout);
    const Eigen::RowVector2d u = layout.row(1) - layout.row(0), v = layout.row(2) - layout.row(0);
    EXPECT_GT(std::abs(u.x() * v.y() - u.y() * v.x()), 0.1) << "a proper triangle";
    expect_similar_distances(layout, features, 1e-12);
  }
}

TEST_P(LayoutMethodTest, KeyframesOnALineInShapeSpaceAreRefused) {
  const RowMatrix direction = gaussian(1, 20, 2), origin = gaussian(1, 20, 3);
  RowMatrix average_of_two(3, 20);
  average_of_two << origin, origin + direction, origin + 0.5 * direction;
  RowMatrix along_a_line(6, 20);
  for (int i = 0; i < 6; ++i) along_a_line.row(i) = origin + (i * i - 2.0) * direction;
  for (const RowMatrix& features : {average_of_two, along_a_line}) {
    expect_invalid([&] { compute_layout(features, options_for(GetParam())); },
                   {"keyframes lie on a line in shape space", "give their 2D positions explicitly"});
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, LayoutMethodTest, ::testing::ValuesIn(kMethods), method_name);

TEST(LayoutTest, LleKeepsTheNeighboursOfABentGrid) {
  constexpr int kColumns = 5, kRows = 4;
  std::mt19937 random(4);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  RowMatrix sheet(kColumns * kRows, 3);
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) {
      const double u = c + jitter(random), v = r + jitter(random), radius = 3.0;
      sheet.row(r * kColumns + c) << radius * std::sin(u / radius), v, radius * (1.0 - std::cos(u / radius));
    }
  }
  const Points2 layout = compute_layout(embedded(sheet, 40, 5));
  for (int i = 0; i < layout.rows(); ++i) {
    const int j = nearest_in_layout(layout, i);
    EXPECT_EQ(std::abs(i % kColumns - j % kColumns) + std::abs(i / kColumns - j / kColumns), 1)
        << "the layout's nearest neighbour of grid point " << i << " is grid point " << j;
  }
}

TEST(LayoutTest, WhitenedEmbeddingsPutKeyframeZeroOnTheNegativeXAxis) {
  // LLE's and LTSA's coordinates are orthonormal eigenvectors: their covariance has no principal axis.
  for (LayoutMethod method : {LayoutMethod::LLE, LayoutMethod::LTSA}) {
    const Points2 layout = compute_layout(gaussian(10, 30, 15), options_for(method));
    const Eigen::Matrix2d covariance = layout.transpose() * layout / 10.0;
    EXPECT_NEAR(covariance(0, 0), covariance(1, 1), 1e-12) << method_name({method, 0});
    EXPECT_NEAR(layout(0, 1), 0.0, 1e-12) << method_name({method, 0});
    EXPECT_LT(layout(0, 0), 0.0) << method_name({method, 0});
  }
}

TEST(LayoutTest, DefaultNeighbourCountIsHalfTheKeyframesRoundedUp) {
  for (int n : {9, 10}) {
    const RowMatrix features = gaussian(n, 30, static_cast<unsigned>(n));
    const Points2 by_default = compute_layout(features);
    const int half = (n + 1) / 2;
    EXPECT_TRUE(compute_layout(features, options_for(LayoutMethod::LLE, half)) == by_default) << "n = " << n;
    EXPECT_FALSE(compute_layout(features, options_for(LayoutMethod::LLE, half + 1)) == by_default) << "n = " << n;
    EXPECT_FALSE(compute_layout(features, options_for(LayoutMethod::LLE, half - 1)) == by_default) << "n = " << n;
  }
}

TEST(LayoutTest, NeighbourCountIsClampedToTheUsableRange) {
  const RowMatrix features = gaussian(8, 30, 8);
  const auto layout = [&](LayoutMethod method, int k) { return compute_layout(features, options_for(method, k)); };
  EXPECT_TRUE(layout(LayoutMethod::LLE, 1) == layout(LayoutMethod::LLE, 2));
  EXPECT_TRUE(layout(LayoutMethod::LLE, 100) == layout(LayoutMethod::LLE, 7));
  EXPECT_TRUE(layout(LayoutMethod::LTSA, 2) == layout(LayoutMethod::LTSA, 3)) << "LTSA needs 4 points per patch";
}

TEST(LayoutTest, NeighbourCountGrowsUntilTheNeighbourGraphIsConnected) {
  // Two clusters of 4, far apart: with 2 or 3 neighbours each cluster only sees itself.
  RowMatrix features = gaussian(8, 30, 9);
  features.bottomRows(4).array() += 100.0;
  for (LayoutMethod method : kMethods) {
    const Points2 connected = compute_layout(features, options_for(method, 4));
    EXPECT_TRUE(compute_layout(features, options_for(method, 2)) == connected) << method_name({method, 0});
    expect_normalised(connected);
  }
}

TEST(LayoutTest, IsomapOfAPathFallsBackToThePcaOfTheFeatures) {
  // An L of unit steps: with 2 neighbours the graph is the path itself, whose geodesic distances are
  // those of a line, so Isomap collapses; PCA keeps the L, which is planar, exactly.
  RowMatrix corner(7, 2);
  corner << 0, 0, 1, 0, 2, 0, 3, 0, 3, 1, 3, 2, 3, 3;
  const Points2 layout = compute_layout(embedded(corner, 30, 6), options_for(LayoutMethod::Isomap, 2));
  expect_normalised(layout);
  expect_similar_distances(layout, corner, 1e-12);
}

TEST(LayoutTest, DuplicateKeyframesAreRefusedByIndex) {
  RowMatrix features = gaussian(6, 20, 10);
  features.row(4) = features.row(1) * (1.0 + 1e-14);
  expect_invalid([&] { compute_layout(features); }, {"keyframes 1 and 4", "same feature vector"});
  features.row(4) = features.row(1) * (1.0 + 1e-9);
  EXPECT_NO_THROW(compute_layout(features)) << "distinct keyframes, however close, have a layout";
}

TEST(LayoutTest, NonFiniteFeaturesAreRefused) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    RowMatrix features = gaussian(5, 10, 11);
    features(2, 7) = bad;
    expect_invalid([&] { compute_layout(features); }, {"features row 2", "NaN or infinite"});
  }
}

TEST(LayoutTest, FewerThanThreeKeyframesAreRefused) {
  for (int n : {0, 1, 2}) {
    expect_invalid([&] { compute_layout(gaussian(n, 10, 12)); }, {"at least 3 keyframes", "got " + std::to_string(n)});
  }
}

TEST(LayoutTest, InvalidOptionsAreRefused) {
  const RowMatrix features = gaussian(5, 10, 13);
  expect_invalid([&] { compute_layout(features, options_for(LayoutMethod::LLE, -1)); }, {"neighbours", "-1"});
  for (double bad : {-1e-3, std::numeric_limits<double>::quiet_NaN()}) {
    LayoutOptions options;
    options.regularization = bad;
    expect_invalid([&] { compute_layout(features, options); }, {"regularization"});
  }
}

TEST(LayoutTest, ExtremeFeatureScalesGiveTheSameLayout) {
  const RowMatrix features = gaussian(8, 20, 14);
  const Points2 layout = compute_layout(features);
  for (double scale : {1e-200, 1e200}) {
    EXPECT_LT((compute_layout(scale * features) - layout).cwiseAbs().maxCoeff(), 1e-9) << "scale " << scale;
  }
}

}  // namespace
}  // namespace shape_manifold

namespace shape_manifold::test {
namespace {

// The Sequence layout puts the keys on a circle in their visiting order at equal chords, turning the same
// way at every key (closed: the last chord back to the first key is as long as the others).
TEST(SequenceLayoutTest, PlacesTheKeysInTheirOrderAtEqualStepsOfACircle) {
  const RowMatrix features = gaussian(7, 12, 4);
  for (bool closed : {false, true}) {
    LayoutOptions options;
    options.method = LayoutMethod::Sequence;
    options.order = {3, 0, 6, 2, 5, 1, 4};
    options.closed = closed;
    const Points2 points = compute_layout(features, options);
    ASSERT_EQ(points.rows(), 7);
    EXPECT_LT(points.colwise().mean().norm(), 1e-12);
    std::vector<int> walk = options.order;
    if (closed) walk.push_back(walk.front());
    const double chord = (points.row(walk[1]) - points.row(walk[0])).norm();
    for (std::size_t i = 0; i + 1 < walk.size(); ++i) {
      const Eigen::RowVector2d a = points.row(walk[i]), b = points.row(walk[i + 1]);
      EXPECT_NEAR((b - a).norm(), chord, 1e-12) << "chord " << i;
      if (i + 2 < walk.size()) {
        const Eigen::RowVector2d c = points.row(walk[i + 2]);
        EXPECT_GT((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x(), 0.0) << "turns left at " << i + 1;
      }
    }
    EXPECT_NEAR(chord, closed ? 2.0 * std::sin(3.14159265358979323846 / 7) : 2.0 * std::sin(0.125 * 3.14159265358979323846),
                1e-12);
  }
}

TEST(SequenceLayoutTest, AnEmptyOrderIsTheIndexOrder) {
  LayoutOptions options;
  options.method = LayoutMethod::Sequence;
  const Points2 implicit = compute_layout(gaussian(5, 8, 2), options);
  options.order = {0, 1, 2, 3, 4};
  EXPECT_EQ(compute_layout(gaussian(5, 8, 2), options), implicit);
}

TEST(SequenceLayoutTest, AnOrderMissingOrRepeatingAKeyframeIsRefused) {
  LayoutOptions options;
  options.method = LayoutMethod::Sequence;
  for (const std::vector<int>& order : {std::vector<int>{0, 1, 2}, {0, 1, 2, 3, 3}, {0, 1, 2, 3, 5}, {0, 1, 2, 3, -1}}) {
    options.order = order;
    EXPECT_THROW(compute_layout(gaussian(5, 8, 2), options), std::invalid_argument);
  }
}

}  // namespace
}  // namespace shape_manifold::test
