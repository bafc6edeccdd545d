#include "shape_manifold/keyframe_sequence.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

namespace shape_manifold::test {
namespace {

// A random visit of `keys` keys among n, revisiting some but never one twice in a row (nor, when
// closed, ending on the first).
std::vector<int> random_order(int n, int keys, bool closed, unsigned seed) {
  std::mt19937 generator(seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> order;
  while (static_cast<int>(order.size()) < keys) {
    const int key = pick(generator);
    const bool repeats = !order.empty() && key == order.back();
    const bool closes_on_first = closed && static_cast<int>(order.size()) == keys - 1 && key == order.front();
    if (!repeats && !closes_on_first) order.push_back(key);
  }
  return order;
}

struct Family {
  int n;
  int keys;
  bool closed;
};

// Increasing times of `count` keys, gaps drawn from [0.5, 2.5]: keys at uneven times.
std::vector<double> uneven_times(int count, unsigned seed) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<double> gap(0.5, 2.5);
  std::vector<double> times{-1.0};
  while (static_cast<int>(times.size()) < count) times.push_back(times.back() + gap(generator));
  return times;
}

class KeyframeSequenceFamily : public ::testing::TestWithParam<Family> {
 protected:
  // Random orders, every other one with its keys at uneven times, every fourth with its speed evened out
  // under a random metric.
  std::vector<KeyframeSequence> sequences() const {
    std::vector<KeyframeSequence> all;
    for (unsigned seed = 1; seed <= 8; ++seed) {
      const std::vector<int> order = random_order(GetParam().n, GetParam().keys, GetParam().closed, seed);
      const int times = static_cast<int>(order.size()) + (GetParam().closed ? 1 : 0);
      KeyframeSequence sequence(GetParam().n, order, GetParam().closed,
                                seed % 2 ? std::vector<double>{} : uneven_times(times, seed));
      if (seed % 4 < 2) {
        std::srand(seed);
        const Eigen::MatrixXd root = Eigen::MatrixXd::Random(GetParam().n, GetParam().n);
        sequence = sequence.with_even_speed(root * root.transpose());
      }
      all.push_back(std::move(sequence));
    }
    return all;
  }
};

// The parameter at time t of a sequence.
double at_time(const KeyframeSequence& sequence, double t) { return sequence.parameters_at_times({t}).front(); }

// One-sided first and second differences of f in time at a key (time t) from the right and, from the
// left, at time `left` (the same key; a closed sequence's seam its end): velocity and acceleration must
// agree from both sides, to the differences' truncation (relative to their size: a short segment's
// curve bends more sharply).
template <class F>
void expect_c2_at(const F& f, double t, double left, double h, const std::string& what) {
  const double right_velocity = (-3.0 * f(t) + 4.0 * f(t + h) - f(t + 2 * h)) / (2 * h);
  const double left_velocity = (3.0 * f(left) - 4.0 * f(left - h) + f(left - 2 * h)) / (2 * h);
  EXPECT_NEAR(right_velocity, left_velocity, 1e-4 * std::max(1.0, std::abs(right_velocity))) << "velocity at " << what;
  const double right_acceleration = (2.0 * f(t) - 5.0 * f(t + h) + 4.0 * f(t + 2 * h) - f(t + 3 * h)) / (h * h);
  const double left_acceleration = (2.0 * f(left) - 5.0 * f(left - h) + 4.0 * f(left - 2 * h) - f(left - 3 * h)) / (h * h);
  EXPECT_NEAR(right_acceleration, left_acceleration, 1e-3 * std::max(1.0, std::abs(right_acceleration)))
      << "acceleration at " << what;
}

// The keys a frame on `segment` may draw on: the segment's two keys and their neighbours in the order.
std::set<int> neighbourhood(const KeyframeSequence& sequence, int segment) {
  const int keys = static_cast<int>(sequence.order().size());
  std::set<int> allowed;
  for (int offset = -1; offset <= 2; ++offset) {
    int position = segment + offset;
    position = sequence.closed() ? ((position % keys) + keys) % keys : std::clamp(position, 0, keys - 1);
    allowed.insert(sequence.order()[position]);
  }
  return allowed;
}

TEST_P(KeyframeSequenceFamily, WeightsSumToOneAndHitEveryKeyExactly) {
  for (const KeyframeSequence& sequence : sequences()) {
    for (double s = 0.0; s <= sequence.segment_count(); s += 0.0625) {
      EXPECT_NEAR(sequence.weights(s).sum(), 1.0, 1e-14);
    }
    for (int i = 0; i < sequence.segment_count(); ++i) {
      Eigen::VectorXd expected = Eigen::VectorXd::Zero(sequence.keyframe_count());
      expected[sequence.order()[i]] = 1.0;
      EXPECT_EQ(sequence.weights(i), expected) << "key " << i;
    }
  }
}

TEST_P(KeyframeSequenceFamily, OnlyTheSegmentsKeysAndTheirNeighboursInTheOrderCarryWeight) {
  for (const KeyframeSequence& sequence : sequences()) {
    for (int segment = 0; segment < sequence.segment_count(); ++segment) {
      const std::set<int> allowed = neighbourhood(sequence, segment);
      for (double t = 0.03125; t < 1.0; t += 0.0625) {
        const Eigen::VectorXd weights = sequence.weights(segment + t);
        for (int key = 0; key < sequence.keyframe_count(); ++key) {
          if (!allowed.count(key)) EXPECT_EQ(weights[key], 0.0) << "key " << key << " on segment " << segment;
        }
      }
    }
  }
}

// Values, first and second derivatives of a scalar curve sum_j c_j(s) v_j agree from both sides of every
// interior key (one-sided differences of step h: the mismatch shrinks with h only where the curve is C2).
TEST_P(KeyframeSequenceFamily, CurvesThroughTheKeysAreC2AtEveryKey) {
  std::mt19937 generator(7);
  std::normal_distribution<double> value;
  for (const KeyframeSequence& sequence : sequences()) {
    Eigen::VectorXd values(sequence.keyframe_count());
    for (auto& v : values) v = value(generator);
    const auto f = [&](double t) { return sequence.weights(at_time(sequence, t)).dot(values); };
    const std::vector<double>& times = sequence.key_times();
    for (int key = sequence.closed() ? 0 : 1; key < sequence.segment_count(); ++key) {
      expect_c2_at(f, times[key], key == 0 ? times.back() : times[key], 2.5e-4, "key " + std::to_string(key));
    }
  }
}

// Random n x D values (standard normal): with a still ratio of 1/2, some keys' changes fall below it.
RowMatrix random_values(const KeyframeSequence& sequence, int columns, unsigned seed) {
  std::mt19937 generator(seed);
  std::normal_distribution<double> value;
  RowMatrix values(sequence.keyframe_count(), columns);
  for (Eigen::Index i = 0; i < values.size(); ++i) values.data()[i] = value(generator);
  return values;
}

TEST_P(KeyframeSequenceFamily, BlendWithAStillRatioOf0IsTheWeightsBlend) {
  for (const KeyframeSequence& sequence : sequences()) {
    const RowMatrix values = random_values(sequence, 5, 3);
    for (double s = 0.0; s <= sequence.segment_count(); s += 0.0625) {
      const Eigen::VectorXd expected = values.transpose() * sequence.weights(s);
      EXPECT_LT((sequence.blend(s, values, 1, 0.0) - expected).cwiseAbs().maxCoeff(), 1e-13) << s;
    }
  }
}

// With a still ratio of 1/2, many columns have their velocity at a key scaled down: still interpolating and C2.
TEST_P(KeyframeSequenceFamily, BlendHitsEveryKeyAndIsC2AtEveryKey) {
  for (const KeyframeSequence& sequence : sequences()) {
    const RowMatrix values = random_values(sequence, 4, 5);
    const int keys = static_cast<int>(sequence.order().size());
    for (int i = 0; i < keys; ++i) {
      EXPECT_LT((sequence.blend(i, values, 1, 0.5) - values.row(sequence.order()[i]).transpose()).cwiseAbs().maxCoeff(), 1e-14);
    }
    for (int c = 0; c < 4; ++c) {
      const auto f = [&](double t) { return sequence.blend(at_time(sequence, t), values, 1, 0.5)[c]; };
      const std::vector<double>& times = sequence.key_times();
      for (int key = sequence.closed() ? 0 : 1; key < sequence.segment_count(); ++key) {
        expect_c2_at(f, times[key], key == 0 ? times.back() : times[key], 2.5e-4, "key " + std::to_string(key));
      }
    }
  }
}

// A column that a segment's two keys agree on keeps their value over the whole segment, where with the
// weights alone it leans towards the neighbouring keys (an overshoot, which a sequence returning to the
// same key on both sides of the segment does not have).
TEST_P(KeyframeSequenceFamily, ColumnsThatTwoConsecutiveKeysAgreeOnStayStillBetweenThem) {
  double overshoot = 0.0;
  for (const KeyframeSequence& sequence : sequences()) {
    if (sequence.order().size() < 3) continue;  // two keys only: a still column is still everywhere anyway
    for (int segment = 0; segment < sequence.segment_count(); ++segment) {
      RowMatrix values = random_values(sequence, 3, 11 + segment);
      const int from = sequence.order()[segment];
      const int to = sequence.order()[(segment + 1) % sequence.order().size()];
      values(to, 1) = values(from, 1);
      for (double t = 0.0625; t < 1.0; t += 0.0625) {
        EXPECT_NEAR(sequence.blend(segment + t, values)[1], values(from, 1), 1e-14) << "segment " << segment;
        overshoot = std::max(overshoot, std::abs(sequence.weights(segment + t).dot(values.col(1)) - values(from, 1)));
      }
    }
  }
  if (GetParam().keys > 2) EXPECT_GT(overshoot, 1e-3) << "the weights alone lean";
}

// A segment's blend depends on its keys and their neighbours in the order only, as its weights do.
TEST_P(KeyframeSequenceFamily, BlendDependsOnTheSegmentsKeysAndTheirNeighboursOnly) {
  for (const KeyframeSequence& sequence : sequences()) {
    const RowMatrix values = random_values(sequence, 4, 7);
    for (int segment = 0; segment < sequence.segment_count(); ++segment) {
      const std::set<int> allowed = neighbourhood(sequence, segment);
      RowMatrix changed = values;
      for (int key = 0; key < sequence.keyframe_count(); ++key) {
        if (!allowed.count(key)) changed.row(key).array() += 10.0;
      }
      for (double t = 0.0; t <= 1.0; t += 0.125) {
        EXPECT_EQ(sequence.blend(segment + t, changed, 1, 0.5), sequence.blend(segment + t, values, 1, 0.5)) << segment;
      }
    }
  }
}

TEST_P(KeyframeSequenceFamily, KeysReadAreTheSegmentsKeysAndTheirNeighbours) {
  for (const KeyframeSequence& sequence : sequences()) {
    for (int segment = 0; segment < sequence.segment_count(); ++segment) {
      for (double t : {0.0, 0.5, 0.875}) {
        const std::vector<int> keys = sequence.keys_read(segment + t);
        EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
        EXPECT_EQ(std::set<int>(keys.begin(), keys.end()), neighbourhood(sequence, segment)) << segment;
      }
    }
    EXPECT_EQ(sequence.keys_read(sequence.segment_count()), sequence.keys_read(sequence.segment_count() - 0.5));
  }
}

// Points blended in groups of 3 turn with their keys; blended coordinate by coordinate they do not,
// where a point moves along one axis before a key and along another after it.
TEST(KeyframeSequence, GroupsOfCoordinatesTurnWithTheKeys) {
  const KeyframeSequence sequence(3, {0, 1, 2});
  RowMatrix points(3, 6);
  points.row(0) << 0.0, 0.0, 0.0, 1.0, 1.0, 1.0;
  points.row(1) << 1.0, 0.0, 0.0, 1.0, 1.0, 1.0;  // the first point moves along x, then along y
  points.row(2) << 1.0, 1.0, 0.0, 1.0, 1.0, 1.5;  // the second stays, then moves along z
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 0.5).normalized()).toRotationMatrix();
  const auto turned = [&](const RowMatrix& rows) {
    RowMatrix out(rows.rows(), rows.cols());
    for (Eigen::Index r = 0; r < rows.rows(); ++r) {
      for (int p = 0; p < 2; ++p) out.block<1, 3>(r, 3 * p) = (turn * rows.block<1, 3>(r, 3 * p).transpose()).transpose();
    }
    return out;
  };
  double by_coordinate = 0.0;
  for (double s = 0.0625; s < 2.0; s += 0.0625) {
    RowMatrix blended(1, 6), blended_turned(1, 6), coordinatewise(1, 6), coordinatewise_turned(1, 6);
    blended.row(0) = sequence.blend(s, points, 3).transpose();
    blended_turned.row(0) = sequence.blend(s, turned(points), 3).transpose();
    EXPECT_LT((turned(blended) - blended_turned).cwiseAbs().maxCoeff(), 1e-14) << s;
    coordinatewise.row(0) = sequence.blend(s, points, 1).transpose();
    coordinatewise_turned.row(0) = sequence.blend(s, turned(points), 1).transpose();
    by_coordinate = std::max(by_coordinate, (turned(coordinatewise) - coordinatewise_turned).cwiseAbs().maxCoeff());
    // The second point stays where its first two keys agree.
    if (s < 1.0) EXPECT_LT((blended.block<1, 3>(0, 3) - points.block<1, 3>(0, 3)).cwiseAbs().maxCoeff(), 1e-15) << s;
  }
  EXPECT_GT(by_coordinate, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Orders, KeyframeSequenceFamily,
                         ::testing::Values(Family{2, 2, false}, Family{3, 2, true}, Family{4, 4, false},
                                           Family{6, 6, true}, Family{12, 20, false}, Family{9, 15, true}));

// Largest second difference across the columns of any row: the sharpest bend of a profile.
double sharpest_bend(const RowMatrix& rows) {
  const Eigen::Index D = rows.cols();
  return (rows.rightCols(D - 2) - 2.0 * rows.middleCols(1, D - 2) + rows.leftCols(D - 2)).cwiseAbs().maxCoeff();
}

// A face rig's local key fades out across the mesh: columns are positions along a profile, one key moves
// every column, the next only some, its change falling smoothly to 0 over a band. With a still ratio as
// high as the manifold's vertex blend uses, the velocity a key gives each column then fades as smoothly,
// whatever the two changes' sizes: the frames bend no more sharply across the columns than the keys do,
// where a share proportional to the smaller change broke off at the ratio, a crease inside the band.
TEST(KeyframeSequence, AKeysFalloffBlendsWithoutACrease) {
  constexpr double kRatio = 0.3;
  const int columns = 401;
  Eigen::RowVectorXd fade(columns);
  for (int c = 0; c < columns; ++c) {
    const double x = std::clamp((c / (columns - 1.0) - 0.3) / 0.4, 0.0, 1.0);
    fade[c] = x * x * (3.0 - 2.0 * x);
  }
  for (bool closed : {false, true}) {
    const KeyframeSequence sequence(5, {0, 1, 2, 3, 4}, closed);
    for (double local_size : {0.05, 0.3, 1.0, 3.0}) {
      RowMatrix keys = RowMatrix::Zero(5, columns);
      keys.row(1).setConstant(1.0);         // moves every column
      keys.row(3) = local_size * fade;      // moves the band and beyond, fading out inside the band
      std::vector<double> parameters;
      for (double s = 0.0; s < sequence.segment_count(); s += 1.0 / 32.0) parameters.push_back(s);
      EXPECT_LT(sharpest_bend(sequence.blend(parameters, keys, 1, kRatio)), 1.05 * sharpest_bend(keys))
          << "local key of size " << local_size << (closed ? ", closed" : ", open");
    }
  }
}

TEST(KeyframeSequence, ReproducesQuadraticMotionAwayFromTheEnds) {
  const KeyframeSequence sequence(7, {0, 1, 2, 3, 4, 5, 6});
  const auto quadratic = [](double s) { return 0.3 - 1.2 * s + 0.7 * s * s; };
  Eigen::VectorXd values(7);
  for (int k = 0; k < 7; ++k) values[k] = quadratic(k);
  for (double s = 1.0; s <= 5.0; s += 0.125) EXPECT_NEAR(sequence.weights(s).dot(values), quadratic(s), 1e-12) << s;
}

// Keys at uneven times of a motion at constant speed: the curve is that motion, ends included.
TEST(KeyframeSequence, KeysAtUnevenTimesOfASteadyMotionGiveItSteady) {
  const std::vector<double> times{0.0, 0.5, 2.0, 2.75, 5.0, 5.5, 8.0};
  const KeyframeSequence sequence(7, {0, 1, 2, 3, 4, 5, 6}, false, times);
  const auto steady = [](double t) { return 0.3 - 1.2 * t; };
  Eigen::VectorXd values(7);
  for (int k = 0; k < 7; ++k) values[k] = steady(times[k]);
  for (double t = times.front(); t <= times.back(); t += 0.0625) {
    EXPECT_NEAR(sequence.weights(at_time(sequence, t)).dot(values), steady(t), 1e-12) << t;
  }
  EXPECT_EQ(sequence.parameters_at_times(times), (std::vector<double>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_DOUBLE_EQ(at_time(sequence, 1.25), 1.5);   // halfway through the second segment
}

// A short gap next to a long one: the long segment does not swing past its keys (weights beyond [0, 1]
// only by a little), as the slope of the parabola through the three keys alone, dominated by the short
// gap, would send it (to weights of -0.74 and 1.59 for keys at 1, 17 and 20).
TEST(KeyframeSequence, AShortGapNextToALongOneSendsNoSegmentFarPastItsKeys) {
  for (const std::vector<double>& times : {std::vector<double>{1, 17, 20}, std::vector<double>{1, 3, 20},
                                           std::vector<double>{0, 1, 11, 12}, std::vector<double>{1, 3, 4, 8, 11, 12, 17, 20}}) {
    const int keys = static_cast<int>(times.size());
    std::vector<int> order(keys);
    std::iota(order.begin(), order.end(), 0);
    const KeyframeSequence sequence(keys, order, false, times);
    double lowest = 0.0, highest = 1.0;
    for (double s = 0.0; s <= keys - 1; s += 1.0 / 64) {
      lowest = std::min(lowest, sequence.weights(s).minCoeff());
      highest = std::max(highest, sequence.weights(s).maxCoeff());
    }
    EXPECT_GT(lowest, -0.2) << "keys at " << times.front() << " .. " << times.back();
    EXPECT_LT(highest, 1.05) << "keys at " << times.front() << " .. " << times.back();
  }
}

// Times in equal steps are the sequence without times, whatever their unit.
TEST(KeyframeSequence, KeysAtEvenTimesAreTheSequenceWithoutTimes) {
  for (const bool closed : {false, true}) {
    const KeyframeSequence plain(4, {0, 2, 1, 3}, closed);
    const KeyframeSequence timed(4, {0, 2, 1, 3}, closed, closed ? std::vector<double>{10, 14, 18, 22, 26}
                                                                   : std::vector<double>{10, 14, 18, 22});
    const RowMatrix values = RowMatrix::Random(4, 3);
    for (double s = 0.0; s <= plain.segment_count(); s += 0.125) {
      EXPECT_LT((plain.weights(s) - timed.weights(s)).cwiseAbs().maxCoeff(), 1e-14) << s;
      EXPECT_LT((plain.blend(s, values, 3) - timed.blend(s, values, 3)).cwiseAbs().maxCoeff(), 1e-14) << s;
    }
    EXPECT_EQ(plain.sample_parameters(11), timed.sample_parameters(11));
  }
}

// Uneven times: samples in equal steps of time, each key on the sample at its time.
TEST(KeyframeSequence, SamplesOfKeysAtUnevenTimesAreEvenInTime) {
  const KeyframeSequence open(3, {0, 1, 2}, false, {1.0, 3.0, 4.0});
  EXPECT_EQ(open.sample_parameters(4), (std::vector<double>{0.0, 0.5, 1.0, 2.0}));
  const KeyframeSequence closed(3, {0, 1, 2}, true, {1.0, 3.0, 4.0, 8.0});
  EXPECT_EQ(closed.sample_parameters(7), (std::vector<double>{0.0, 0.5, 1.0, 2.0, 2.25, 2.5, 2.75}));
}

// Keys round a circle (the metric: the Gram matrix of their points, so weights' lengths are the blended
// point's): the central difference is shorter than the chords, and the curve slows at every key; evened
// out, the speed along the curve varies far less, where it goes straight on nothing changes, and a
// sequence that turns back (a key between two alike) keeps its velocity of nought.
TEST(KeyframeSequence, EvenSpeedKeepsTheMotionFromSlowingWhereTheSequenceTurns) {
  const int n = 6;
  Eigen::MatrixXd points(n, 2);
  for (int k = 0; k < n; ++k) points.row(k) << std::cos(2 * M_PI * k / n), std::sin(2 * M_PI * k / n);
  const Eigen::MatrixXd metric = points * points.transpose();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  const KeyframeSequence plain(n, order, true);
  const KeyframeSequence even = plain.with_even_speed(metric);
  const auto speed_ratio = [&](const KeyframeSequence& sequence) {
    std::vector<double> speeds;
    for (double s = 0.0; s < n; s += 1.0 / 64) {
      const Eigen::VectorXd step = sequence.weights(s + 1.0 / 64 > n ? n : s + 1.0 / 64) - sequence.weights(s);
      speeds.push_back(std::sqrt(step.dot(metric * step)));
    }
    return *std::max_element(speeds.begin(), speeds.end()) / *std::min_element(speeds.begin(), speeds.end());
  };
  EXPECT_GT(speed_ratio(plain), 1.3);
  EXPECT_LT(speed_ratio(even), 1.1);
  for (int k = 0; k < n; ++k) EXPECT_LT((even.weights(k) - Eigen::VectorXd::Unit(n, k)).cwiseAbs().maxCoeff(), 1e-14);
  Eigen::MatrixXd line(n, 1);
  for (int k = 0; k < n; ++k) line(k, 0) = k * k;   // straight on, at uneven steps
  const KeyframeSequence open(n, order);
  const KeyframeSequence straight = open.with_even_speed(line * line.transpose());
  const KeyframeSequence back(3, {0, 1, 2}, false);
  Eigen::MatrixXd there_and_back(3, 1);
  there_and_back << 0.0, 1.0, 0.0;
  const KeyframeSequence turned = back.with_even_speed(there_and_back * there_and_back.transpose());
  for (double s = 0.0; s <= n - 1; s += 0.125) EXPECT_EQ(straight.weights(s), open.weights(s)) << s;
  for (double s = 0.0; s <= 2; s += 0.125) EXPECT_EQ(turned.weights(s), back.weights(s)) << s;
  // At uneven times a key between two alike gets a velocity from the parabola through them; the motion
  // still goes back the way it came there, an extreme where it comes to rest: nothing is lengthened, open
  // or closed (a cycle of two keys).
  const KeyframeSequence back_timed(3, {0, 1, 2}, false, {0.0, 3.0, 12.0});
  const KeyframeSequence cycle_timed(2, {0, 1}, true, {0.0, 3.0, 12.0});
  Eigen::MatrixXd two(2, 1);
  two << 0.0, 1.0;
  const KeyframeSequence back_even = back_timed.with_even_speed(there_and_back * there_and_back.transpose());
  const KeyframeSequence cycle_even = cycle_timed.with_even_speed(two * two.transpose());
  for (double s = 0.0; s <= 2; s += 0.125) {
    EXPECT_EQ(back_even.weights(s), back_timed.weights(s)) << s;
    EXPECT_EQ(cycle_even.weights(s), cycle_timed.weights(s)) << s;
  }
  EXPECT_THROW(plain.with_even_speed(Eigen::MatrixXd::Identity(2, 2)), std::invalid_argument);
  EXPECT_THROW(plain.with_even_speed(metric, 0.5), std::invalid_argument);
}

TEST(KeyframeSequence, OpenEndsAreNatural) {
  const KeyframeSequence sequence(4, {0, 1, 2, 3});
  const Eigen::Vector4d values(0.0, 1.0, 3.0, 2.0);
  const double h = 1e-3;
  const auto f = [&](double s) { return sequence.weights(s).dot(values); };
  EXPECT_NEAR((2.0 * f(0.0) - 5.0 * f(h) + 4.0 * f(2 * h) - f(3 * h)) / (h * h), 0.0, 1e-3);
  EXPECT_NEAR((2.0 * f(3.0) - 5.0 * f(3.0 - h) + 4.0 * f(3.0 - 2 * h) - f(3.0 - 3 * h)) / (h * h), 0.0, 1e-3);
}

TEST(KeyframeSequence, PerSegmentParametersPutEveryKeyOnAFrame) {
  for (bool closed : {false, true}) {
    const KeyframeSequence sequence(5, {3, 1, 4, 0}, closed);
    const std::vector<double> parameters = sequence.parameters_per_segment(6);
    ASSERT_EQ(parameters.size(), closed ? 24u : 19u);
    for (int i = 0; i < sequence.segment_count(); ++i) EXPECT_EQ(parameters[6 * i], i);
    const std::vector<double> uniform = sequence.sample_parameters(closed ? 24 : 19);
    for (std::size_t f = 0; f < uniform.size(); ++f) EXPECT_NEAR(uniform[f], parameters[f], 1e-14);
  }
}

// A segment's keys are the key whose weight is 1 at its start and the one whose weight is 1 at its end.
TEST(KeyframeSequence, SegmentKeysAreTheKeysAtTheSegmentsEnds) {
  for (bool closed : {false, true}) {
    const KeyframeSequence sequence(5, {3, 1, 4, 1, 0}, closed);
    for (int i = 0; i < sequence.segment_count(); ++i) {
      for (double t : {0.0, 0.25, 0.999}) {
        const auto [from, to] = sequence.segment_keys(i + t);
        EXPECT_EQ(sequence.weights(i)[from], 1.0) << i;
        EXPECT_EQ(sequence.weights(i + 1)[to], 1.0) << i;
      }
    }
    EXPECT_EQ(sequence.segment_keys(sequence.segment_count()), sequence.segment_keys(sequence.segment_count() - 0.5));
    EXPECT_THROW(sequence.segment_keys(sequence.segment_count() + 0.1), std::invalid_argument);
  }
}

// Whatever the count, every key is a sample (the one nearest its share of the steps) and s increases; with
// 4 samples a segment or more, steps stay between those of the shortest and the longest segment, and the
// speed changes less abruptly than with each segment's samples in equal steps (the other way of putting
// every key on a sample): measured 0.14 to 0.64 times as much.
TEST(KeyframeSequence, EveryKeyIsASampleWhateverTheCount) {
  for (bool closed : {false, true}) {
    const KeyframeSequence sequence(5, {3, 1, 4, 0, 2}, closed);
    const int segments = sequence.segment_count();
    for (int count = segments + 2; count <= 60; ++count) {
      const std::vector<double> parameters = sequence.sample_parameters(count);
      const int steps = closed ? count : count - 1;
      std::vector<double> snapped(static_cast<std::size_t>(steps) + 1);
      for (int j = 0; j < segments; ++j) {
        const long first = std::lround(static_cast<double>(j) * steps / segments);
        const long next = std::lround(static_cast<double>(j + 1) * steps / segments);
        for (long f = first; f <= next; ++f) snapped[f] = j + static_cast<double>(f - first) / (next - first);
        if (j < segments || !closed) EXPECT_EQ(parameters[first], j) << "count " << count << " key " << j;
      }
      if (!closed) EXPECT_EQ(parameters.back(), segments);
      const double ratio = static_cast<double>(steps) / segments;
      double worst = 0.0, worst_snapped = 0.0;
      for (int f = 0; f + 1 < count; ++f) {
        const double step = parameters[f + 1] - parameters[f];
        EXPECT_GT(step, 0.0) << "count " << count << " sample " << f;
        if (ratio >= 4.0) {
          EXPECT_GE(step, 0.9 / std::ceil(ratio)) << "count " << count << " sample " << f;
          EXPECT_LE(step, 1.1 / std::floor(ratio)) << "count " << count << " sample " << f;
        }
        if (f + 2 < count) {
          worst = std::max(worst, std::abs(parameters[f + 2] - 2 * parameters[f + 1] + parameters[f]));
          worst_snapped = std::max(worst_snapped, std::abs(snapped[f + 2] - 2 * snapped[f + 1] + snapped[f]));
        }
      }
      if (ratio >= 4.0) EXPECT_LE(worst, 0.65 * worst_snapped + 1e-12) << "count " << count;
    }
  }
}

// Equal steps of metric length: the length between consecutive samples, measured on a far finer chord
// polygon (another route), is the same everywhere.
TEST(KeyframeSequence, MetricSpacingMakesEqualSteps) {
  std::mt19937 generator(3);
  std::normal_distribution<double> entry;
  Eigen::MatrixXd factor(5, 3);
  for (auto& x : factor.reshaped()) x = entry(generator);
  const Eigen::MatrixXd metric = factor * factor.transpose();
  for (bool closed : {false, true}) {
    const KeyframeSequence sequence(5, {0, 2, 1, 4, 3}, closed);
    const int count = 17;
    std::vector<double> parameters = sequence.sample_parameters(count, metric, 256);
    parameters.push_back(sequence.segment_count());
    const auto length = [&](double a, double b) {
      double total = 0.0;
      const int steps = 2000;
      for (int k = 0; k < steps; ++k) {
        const Eigen::VectorXd d = sequence.weights(a + (b - a) * (k + 1) / steps) - sequence.weights(a + (b - a) * k / steps);
        total += std::sqrt(d.dot(metric * d));
      }
      return total;
    };
    const double whole = length(0.0, sequence.segment_count());
    const int steps = closed ? count : count - 1;
    for (int f = 0; f < steps; ++f) {
      EXPECT_NEAR(length(parameters[f], parameters[f + 1]), whole / steps, 2e-3 * whole / steps) << "step " << f;
    }
  }
}

TEST(KeyframeSequence, ZeroMetricFallsBackToEqualParameterSteps) {
  const KeyframeSequence sequence(3, {0, 1, 2});
  const std::vector<double> parameters = sequence.sample_parameters(5, Eigen::MatrixXd::Zero(3, 3));
  const std::vector<double> uniform = sequence.sample_parameters(5);
  for (std::size_t f = 0; f < uniform.size(); ++f) EXPECT_NEAR(parameters[f], uniform[f], 1e-14);
}

// A key twice in a row is a hold: over that segment every value stays at the key's, and the segments on
// either side come to rest at it and leave it from rest (their velocity there is 0), while the blend stays
// C2; the weights alone would swing out of the key and back. Spaced by a metric, the hold has no length.
TEST(KeyframeSequence, AKeyTwiceInARowIsAHold) {
  std::mt19937 generator(7);
  std::normal_distribution<double> normal;
  RowMatrix values(4, 6);
  for (Eigen::Index i = 0; i < values.size(); ++i) values.data()[i] = normal(generator);
  for (bool closed : {false, true}) {
    const KeyframeSequence sequence(4, {0, 1, 1, 2, 3}, closed);
    for (double t = 0.0; t <= 1.0; t += 0.125) {
      EXPECT_LT((sequence.blend(1.0 + t, values).transpose() - values.row(1)).cwiseAbs().maxCoeff(), 1e-14) << "t " << t;
    }
    const double h = 1e-4;
    for (double key : {1.0, 2.0}) {
      const Eigen::VectorXd at = sequence.blend(key, values);
      const Eigen::VectorXd before = sequence.blend(key - h, values), after = sequence.blend(key + h, values);
      EXPECT_LT((at - before).cwiseAbs().maxCoeff(), 1e-6) << "comes to rest at s = " << key;
      EXPECT_LT((after - at).cwiseAbs().maxCoeff(), 1e-6) << "leaves from rest at s = " << key;
    }
    EXPECT_GT((sequence.weights(1.5) - Eigen::VectorXd::Unit(4, 1)).cwiseAbs().maxCoeff(), 0.01) << "the weights swing";
    const Eigen::MatrixXd metric = values * values.transpose();
    for (double s : sequence.sample_parameters(25, metric)) EXPECT_FALSE(s > 1.0 && s < 2.0) << "a sample inside the hold: " << s;
  }
}

TEST(KeyframeSequence, RefusesBadInput) {
  EXPECT_THROW(KeyframeSequence(3, {0}), std::invalid_argument);
  EXPECT_THROW(KeyframeSequence(3, {0, 3}), std::invalid_argument);
  EXPECT_THROW(KeyframeSequence(3, {-1, 2}), std::invalid_argument);
  EXPECT_THROW(KeyframeSequence(3, {0, 1, 0}, true), std::invalid_argument);
  EXPECT_THROW(KeyframeSequence(0, {0, 1}), std::invalid_argument);
  EXPECT_THROW(KeyframeSequence(3, {0, 1, 2}, false, {0.0, 1.0}), std::invalid_argument);        // one short
  EXPECT_THROW(KeyframeSequence(3, {0, 1, 2}, true, {0.0, 1.0, 2.0}), std::invalid_argument);    // no return
  EXPECT_THROW(KeyframeSequence(3, {0, 1, 2}, false, {0.0, 1.0, 1.0}), std::invalid_argument);   // not increasing
  EXPECT_THROW(KeyframeSequence(3, {0, 1, 2}, false, {0.0, std::nan(""), 2.0}), std::invalid_argument);
  EXPECT_THROW(KeyframeSequence(3, {0, 1, 2}, false, {0.0, 1.0, 2.0}).parameters_at_times({2.5}), std::invalid_argument);
  const KeyframeSequence sequence(3, {0, 1, 2});
  EXPECT_THROW(sequence.weights(2.5), std::invalid_argument);
  EXPECT_THROW(sequence.weights(std::nan("")), std::invalid_argument);
  EXPECT_THROW(sequence.parameters_per_segment(0), std::invalid_argument);
  EXPECT_THROW(sequence.sample_parameters(0), std::invalid_argument);
  EXPECT_THROW(sequence.sample_parameters(4, Eigen::MatrixXd::Identity(2, 2)), std::invalid_argument);
  const RowMatrix values = RowMatrix::Ones(3, 2);
  EXPECT_THROW(sequence.blend(0.5, RowMatrix::Ones(2, 2)), std::invalid_argument);
  EXPECT_THROW(sequence.blend(0.5, values, 1, -0.1), std::invalid_argument);
  EXPECT_THROW(sequence.blend(0.5, values, 1, std::nan("")), std::invalid_argument);
  EXPECT_THROW(sequence.blend(0.5, values, 0), std::invalid_argument);
  EXPECT_THROW(sequence.blend(0.5, values, 3), std::invalid_argument);
  RowMatrix holed = values;
  holed(1, 1) = std::nan("");
  EXPECT_THROW(sequence.blend(0.5, holed), std::invalid_argument);
  EXPECT_THROW(sequence.blend(2.5, values), std::invalid_argument);
}

}  // namespace
}  // namespace shape_manifold::test
