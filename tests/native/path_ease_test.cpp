#include "shape_manifold/path_ease.h"

#include "expect_invalid.h"
#include "shape_manifold/keyframe_sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace shape_manifold::test {
namespace {

double eased(double s, int segments) { return ease_path_ends({s}, segments).front(); }

// Central differences of the ease at s: velocity and acceleration.
double velocity(double s, int segments, double h = 1e-5) {
  return (eased(s + h, segments) - eased(s - h, segments)) / (2.0 * h);
}
double acceleration(double s, int segments, double h = 1e-4) {
  return (eased(s + h, segments) - 2.0 * eased(s, segments) + eased(s - h, segments)) / (h * h);
}

class PathEaseFamily : public ::testing::TestWithParam<int> {};

TEST_P(PathEaseFamily, KeysKeepTheirParametersAndTheMotionIsMonotone) {
  const int segments = GetParam();
  for (int key = 0; key <= segments; ++key) EXPECT_NEAR(eased(key, segments), key, 1e-15) << "key " << key;
  double previous = -1.0;
  for (int f = 0; f <= 400 * segments; ++f) {
    const double now = eased(f / 400.0, segments);
    EXPECT_GT(now, previous) << "s = " << f / 400.0;
    previous = now;
  }
}

TEST_P(PathEaseFamily, StartsAndStopsAtRestAndJoinsTheIdentitySmoothly) {
  const int segments = GetParam();
  const double h = 1e-6;
  // One-sided velocity at the ends, from the first and last 1e-6 of the path.
  EXPECT_LT(eased(h, segments) / h, 1e-5);
  EXPECT_LT((segments - eased(segments - h, segments)) / h, 1e-5);
  if (segments < 2) return;
  for (double join : {1.0, segments - 1.0}) {
    EXPECT_NEAR(velocity(join, segments), 1.0, 1e-8) << "s = " << join;
    // The second difference of a C2 join is of the order of h times the third derivative's jump (6).
    EXPECT_NEAR(acceleration(join, segments), 0.0, 1e-3) << "s = " << join;
  }
  // It speeds up out of the first key and slows down into the last.
  EXPECT_GT(acceleration(0.25, segments), 1.0);
  EXPECT_LT(acceleration(segments - 0.25, segments), -1.0);
  for (double s = 1.0; s <= segments - 1.0; s += 0.125) EXPECT_DOUBLE_EQ(eased(s, segments), s);
}

TEST_P(PathEaseFamily, ASequenceThroughTheKeysEasesInAndOutAndShowsEveryKeyOnItsFrame) {
  const int segments = GetParam();
  std::vector<int> order;
  for (int key = 0; key <= segments; ++key) order.push_back(key % 3 == 2 ? segments + 1 : key);
  const KeyframeSequence sequence(segments + 2, order);
  // Each key a random point of the plane: the motion through them, its speed uneven.
  const RowMatrix keys = RowMatrix::Random(segments + 2, 2);
  const int per_segment = 16;
  const std::vector<double> plain = sequence.parameters_per_segment(per_segment);
  const RowMatrix before = sequence.blend(plain, keys, 2), after = sequence.blend(ease_path_ends(plain, segments), keys, 2);
  for (int key = 0; key <= segments; ++key) {
    EXPECT_NEAR((after.row(key * per_segment) - before.row(key * per_segment)).norm(), 0.0, 1e-14) << "key " << key;
  }
  auto step = [](const RowMatrix& points, Eigen::Index f) { return (points.row(f + 1) - points.row(f)).norm(); };
  const Eigen::Index last = after.rows() - 2;
  // e(1/16) is 0.011: the first step shrinks to about 0.18 of the plain one.
  EXPECT_LT(step(after, 0), 0.25 * step(before, 0));
  EXPECT_LT(step(after, last), 0.25 * step(before, last));
  // The steps grow out of the start one by one: no frame is held still and no frame jumps.
  for (Eigen::Index f = 0; f + 1 < per_segment / 4; ++f) EXPECT_LT(step(after, f), step(after, f + 1)) << "frame " << f;
}

INSTANTIATE_TEST_SUITE_P(SegmentCounts, PathEaseFamily, ::testing::Values(1, 2, 3, 7));

TEST(PathEase, RefusesParametersOffThePathAndPathsWithoutSegments) {
  expect_invalid([] { ease_path_ends({0.5}, 0); }, {"at least 1 segment", "0"});
  expect_invalid([] { ease_path_ends({0.0, 2.5}, 2); }, {"parameter 1", "outside", "[0, 2]"});
  expect_invalid([] { ease_path_ends({-0.1}, 2); }, {"parameter 0", "outside"});
  expect_invalid([] { ease_path_ends({std::nan("")}, 2); }, {"parameter 0"});
}

}  // namespace
}  // namespace shape_manifold::test
