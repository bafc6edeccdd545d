#include "shape_manifold/keyframe_sequence.h"

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace shape_manifold {
namespace {

/// The quintic Hermite basis H0 .. H5 at t in [0, 1]: value, first and second derivative at 0 and at 1,
/// in that pairing (H0 value at 0, H1 value at 1, H2 and H3 first derivatives, H4 and H5 second).
Eigen::Array<double, 6, 1> hermite_basis(double t) {
  const double t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
  Eigen::Array<double, 6, 1> h;
  h << 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5, 10.0 * t3 - 15.0 * t4 + 6.0 * t5, t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
      -4.0 * t3 + 7.0 * t4 - 3.0 * t5, 0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5), 0.5 * (t3 - 2.0 * t4 + t5);
  return h;
}

/// Coefficients over a key's previous, own and next position of its velocity and acceleration, `before`
/// and `after` the gaps (durations) to the key's neighbours (for gaps of 1, the central differences
/// (p_{i+1} - p_{i-1}) / 2 and p_{i+1} - 2 p_i + p_{i-1} of Catmull-Rom). The acceleration is the change
/// of the chords' slopes over half the time between the neighbours. The velocity is the slope of the
/// parabola through the three keys where the gaps are alike and tends to the secant from the previous
/// key to the next as they differ (a share of the parabola's of the shorter gap over the longer): the
/// parabola's follows captured motion closely, but a short gap next to a long one dominates it and sends
/// the long segment far past its keys, where the secant keeps it between them. Both, and so the
/// acceleration, are exact for motion at constant speed.
struct KeyDerivatives {
  Eigen::Vector3d velocity, acceleration;
};

KeyDerivatives key_derivatives(double before, double after) {
  const double span = before + after;
  const double parabola = std::min(before, after) / std::max(before, after);
  // velocity = on_in (p_i - p_{i-1}) + on_out (p_{i+1} - p_i)
  const double on_in = (parabola * after / before + (1.0 - parabola)) / span;
  const double on_out = (parabola * before / after + (1.0 - parabola)) / span;
  KeyDerivatives d;
  d.velocity << -on_in, on_in - on_out, on_out;
  d.acceleration << 2.0 / (before * span), -2.0 * (1.0 / before + 1.0 / after) / span, 2.0 / (after * span);
  return d;
}

/// Weights of keys i - 1, i, i + 1, i + 2 at t in [0, 1] on segment i, whose gaps (durations) are
/// gaps[0] (segment i - 1), gaps[1] (segment i, t's) and gaps[2] (segment i + 1): the quintic Hermite
/// basis in time, with each key's velocity and acceleration from key_derivatives(), the velocities of
/// keys i and i + 1 scaled by speeds[0] and speeds[1].
Eigen::Vector4d local_weights(double t, const std::array<double, 3>& gaps, const std::array<double, 2>& speeds) {
  const Eigen::Array<double, 6, 1> h = hermite_basis(t);
  const double length = gaps[1];
  Eigen::Vector4d weights(0.0, h[0], h[1], 0.0);
  for (int end = 0; end < 2; ++end) {
    const KeyDerivatives d = key_derivatives(gaps[end], gaps[end + 1]);
    weights.segment<3>(end) += length * h[2 + end] * speeds[end] * d.velocity + length * length * h[4 + end] * d.acceleration;
  }
  return weights;
}

/// Throws unless values is n x D and finite, group a positive divisor of D and still_ratio finite and >= 0.
void require_values(const Eigen::Ref<const RowMatrix>& values, int group, double still_ratio, int n) {
  if (values.rows() != n) {
    throw std::invalid_argument("values must have one row per keyframe (" + std::to_string(n) + "), got " +
                                std::to_string(values.rows()));
  }
  if (group < 1 || values.cols() % group != 0) {
    throw std::invalid_argument("group must be a positive divisor of the " + std::to_string(values.cols()) +
                                " columns of values, got " + std::to_string(group));
  }
  if (!values.allFinite()) throw std::invalid_argument("values hold a NaN or infinite entry");
  if (!(std::isfinite(still_ratio) && still_ratio >= 0.0)) {
    throw std::invalid_argument("still_ratio must be finite and >= 0, got " + std::to_string(still_ratio));
  }
}

/// Per column, the share of a key's velocity and acceleration that its group of `group` columns keeps,
/// from q, the group's smaller change (Euclidean length) over the key's two segments, `before` and
/// `after`, over still_ratio times the larger: 1 - (1 - q)^2 below q = 1, else 1. The share is 0 for no
/// change, rises with slope 2 / still_ratio (so a key's velocity is at most about its smaller change
/// over still_ratio) and joins 1 with slope 0: across a local key's falloff, where q runs from 0 to
/// above 1, the share is as smooth as the keys and makes no crease.
Eigen::ArrayXd group_shares(const Eigen::ArrayXd& before, const Eigen::ArrayXd& after, int group, double still_ratio) {
  const Eigen::Index groups = before.size() / group;
  const auto grouped_length = [&](const Eigen::ArrayXd& change) {
    return Eigen::Map<const Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(change.data(), groups, group)
        .matrix().rowwise().norm().array().eval();
  };
  const Eigen::ArrayXd in = grouped_length(before), out = grouped_length(after);
  const Eigen::ArrayXd smaller = in.min(out), bound = still_ratio * in.max(out);
  const Eigen::ArrayXd share = (smaller < bound).select(1.0 - (1.0 - smaller / bound).square(), 1.0);
  Eigen::ArrayXd shares(before.size());
  for (Eigen::Index g = 0; g < groups; ++g) shares.segment(g * group, group).setConstant(share[g]);
  return shares;
}

void require_count(int value, const char* name) {
  if (value < 1) throw std::invalid_argument(std::string(name) + " must be at least 1, got " + std::to_string(value));
}

}  // namespace

KeyframeSequence::KeyframeSequence(int keyframe_count, std::vector<int> order, bool closed, std::vector<double> key_times)
    : keyframe_count_(keyframe_count), order_(std::move(order)), closed_(closed), key_times_(std::move(key_times)) {
  require_count(keyframe_count_, "keyframe_count");
  if (order_.size() < 2) {
    throw std::invalid_argument("a keyframe sequence needs at least 2 keys, got " + std::to_string(order_.size()));
  }
  for (std::size_t i = 0; i < order_.size(); ++i) {
    if (order_[i] < 0 || order_[i] >= keyframe_count_) {
      throw std::invalid_argument("sequence entry " + std::to_string(i) + " is keyframe " + std::to_string(order_[i]) +
                                  ", outside [0, " + std::to_string(keyframe_count_) + ")");
    }
  }
  if (closed_ && order_.front() == order_.back()) {
    throw std::invalid_argument("a closed sequence returns to its first key by itself: do not repeat keyframe " +
                                std::to_string(order_.front()) + " at its end");
  }
  const std::size_t times = static_cast<std::size_t>(segment_count()) + 1;
  if (key_times_.empty()) {
    for (std::size_t i = 0; i < times; ++i) key_times_.push_back(static_cast<double>(i));
  }
  if (key_times_.size() != times) {
    throw std::invalid_argument("key_times needs one time per key" + std::string(closed_ ? " and the time the closed sequence is back at its first, " : ", ") +
                                std::to_string(times) + " entries, got " + std::to_string(key_times_.size()));
  }
  for (std::size_t i = 0; i < times; ++i) {
    if (!std::isfinite(key_times_[i]) || (i > 0 && !(key_times_[i] > key_times_[i - 1]))) {
      std::ostringstream given;
      for (std::size_t j = 0; j < times; ++j) given << (j ? ", " : "") << key_times_[j];
      throw std::invalid_argument("key_times must be finite and increasing, got " + given.str());
    }
  }
  for (std::size_t i = 1; i + 1 < times; ++i) {
    even_ = even_ && key_times_[i + 1] - key_times_[i] == key_times_[1] - key_times_[0];
  }
}

double KeyframeSequence::gap(int segment) const {
  const int segments = segment_count();
  const int j = closed_ ? ((segment % segments) + segments) % segments : std::clamp(segment, 0, segments - 1);
  return key_times_[j + 1] - key_times_[j];
}

double KeyframeSequence::key_speed(int position) const {
  const int keys = static_cast<int>(order_.size());
  if (key_speeds_.empty() || (!closed_ && (position < 0 || position >= keys))) return 1.0;
  return key_speeds_[((position % keys) + keys) % keys];
}

KeyframeSequence KeyframeSequence::with_even_speed(const Eigen::Ref<const Eigen::MatrixXd>& metric,
                                                   double largest_scale) const {
  const int n = keyframe_count_;
  if (metric.rows() != n || metric.cols() != n || !metric.allFinite()) {
    throw std::invalid_argument("metric must be a finite " + std::to_string(n) + " x " + std::to_string(n) + " matrix, got " +
                                std::to_string(metric.rows()) + " x " + std::to_string(metric.cols()));
  }
  if (!(std::isfinite(largest_scale) && largest_scale >= 1.0)) {
    throw std::invalid_argument("largest_scale must be finite and >= 1, got " + std::to_string(largest_scale));
  }
  // The weights of a sequence position (its key, or an open end's extrapolation) as a vector over the keys.
  const auto at = [&](int position) {
    Eigen::VectorXd weights = Eigen::VectorXd::Zero(n);
    for (const auto& [key, coefficient] : position_terms(position)) weights[key] += coefficient;
    return weights;
  };
  const auto length = [&](const Eigen::VectorXd& step) { return std::sqrt(std::max(0.0, step.dot(metric * step))); };
  KeyframeSequence even = *this;
  even.key_speeds_.assign(order_.size(), 1.0);
  for (int i = 0; i < static_cast<int>(order_.size()); ++i) {
    // The key's velocity (key_derivatives(), on_in times the chord in plus on_out times the chord out)
    // against the speed of those chords weighed alike: where the sequence turns, the velocity is shorter
    // and the motion would slow at the key.
    const Eigen::Vector3d v = key_derivatives(gap(i - 1), gap(i)).velocity;
    const double on_in = -v[0], on_out = v[2];
    const Eigen::VectorXd in = at(i) - at(i - 1), out = at(i + 1) - at(i);
    const double chords = on_in * length(in) + on_out * length(out), velocity = length(on_in * in + on_out * out);
    if (!(velocity > 0.0 && chords > velocity)) continue;
    // How far the chords turn: up to 150 degrees the velocity is lengthened fully, then less and less, and
    // not at all where the motion goes back the way it came (cos -1).
    constexpr double kFullUpTo = 1.0 - 0.86602540378443865;  // 1 + cos 150 degrees
    const double lengths = length(in) * length(out);
    const double turn = lengths > 0.0 ? in.dot(metric * out) / lengths : 1.0;
    const double share = std::clamp((1.0 + turn) / kFullUpTo, 0.0, 1.0);
    even.key_speeds_[i] = 1.0 + share * (std::min(largest_scale, chords / velocity) - 1.0);
  }
  return even;
}

std::vector<double> KeyframeSequence::parameters_at_times(const std::vector<double>& times) const {
  std::vector<double> parameters;
  parameters.reserve(times.size());
  for (const double time : times) {
    if (!(std::isfinite(time) && time >= key_times_.front() && time <= key_times_.back())) {
      throw std::invalid_argument("time " + std::to_string(time) + " is outside the keys' times [" +
                                  std::to_string(key_times_.front()) + ", " + std::to_string(key_times_.back()) + "]");
    }
    const auto after = std::upper_bound(key_times_.begin(), key_times_.end(), time);
    const int segment = std::min(static_cast<int>(after - key_times_.begin()) - 1, segment_count() - 1);
    parameters.push_back(segment + std::min(1.0, (time - key_times_[segment]) / gap(segment)));
  }
  return parameters;
}

int KeyframeSequence::segment_count() const {
  const int keys = static_cast<int>(order_.size());
  return closed_ ? keys : keys - 1;
}

std::pair<int, int> KeyframeSequence::segment_keys(double parameter) const {
  const int segment = locate(parameter).first;
  return {order_[segment], order_[(segment + 1) % order_.size()]};
}

std::vector<int> KeyframeSequence::keys_read(double parameter) const {
  const int segment = locate(parameter).first;
  std::vector<int> keys;
  for (int offset = -1; offset <= 2; ++offset) {
    for (const auto& [key, coefficient] : position_terms(segment + offset)) {
      if (coefficient != 0.0) keys.push_back(key);
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

std::pair<int, double> KeyframeSequence::locate(double parameter) const {
  const int segments = segment_count();
  if (!std::isfinite(parameter) || parameter < 0.0 || parameter > segments) {
    throw std::invalid_argument("sequence parameter " + std::to_string(parameter) + " is outside [0, " +
                                std::to_string(segments) + "]");
  }
  const int segment = std::min(static_cast<int>(std::floor(parameter)), segments - 1);
  return {segment, parameter - segment};
}

std::array<std::pair<int, double>, 2> KeyframeSequence::position_terms(int position) const {
  const int keys = static_cast<int>(order_.size());
  if (closed_) return {{{order_[((position % keys) + keys) % keys], 1.0}, {order_[0], 0.0}}};
  if (position < 0) return {{{order_[0], 2.0}, {order_[1], -1.0}}};  // p_{-1} = 2 p_0 - p_1: a natural end
  if (position >= keys) return {{{order_[keys - 1], 2.0}, {order_[keys - 2], -1.0}}};  // p_keys = 2 p_{keys-1} - p_{keys-2}
  return {{{order_[position], 1.0}, {order_[0], 0.0}}};
}

Eigen::RowVectorXd KeyframeSequence::position_row(int position, const Eigen::Ref<const RowMatrix>& values) const {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(values.cols());
  for (const auto& [key, coefficient] : position_terms(position)) {
    if (coefficient != 0.0) row += coefficient * values.row(key);
  }
  return row;
}

Eigen::VectorXd KeyframeSequence::weights(double parameter) const {
  const auto [segment, t] = locate(parameter);
  const Eigen::Vector4d local = local_weights(t, {gap(segment - 1), gap(segment), gap(segment + 1)},
                                              {key_speed(segment), key_speed(segment + 1)});
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(keyframe_count_);
  for (int offset = -1; offset <= 2; ++offset) {
    for (const auto& [key, coefficient] : position_terms(segment + offset)) weights[key] += coefficient * local[offset + 1];
  }
  return weights;
}

Eigen::VectorXd KeyframeSequence::blend(double parameter, const Eigen::Ref<const RowMatrix>& values, int group,
                                        double still_ratio) const {
  const auto [segment, t] = locate(parameter);
  require_values(values, group, still_ratio, keyframe_count_);
  std::array<Eigen::RowVectorXd, 4> p;  // positions segment - 1 .. segment + 2
  for (int offset = -1; offset <= 2; ++offset) p[offset + 1] = position_row(segment + offset, values);
  const Eigen::Array<double, 6, 1> h = hermite_basis(t);
  Eigen::RowVectorXd blended = h[0] * p[1] + h[1] * p[2];
  const double length = gap(segment);
  for (int end = 0; end < 2; ++end) {
    // Key p[1 + end]: its velocity and acceleration (as in local_weights()), each group's scaled by its
    // smaller change over the key's two segments against still_ratio times the larger.
    const KeyDerivatives d = key_derivatives(gap(segment - 1 + end), gap(segment + end));
    const Eigen::ArrayXd before = (p[1 + end] - p[end]).transpose().array();
    const Eigen::ArrayXd after = (p[2 + end] - p[1 + end]).transpose().array();
    const Eigen::ArrayXd share = group_shares(before, after, group, still_ratio);
    const Eigen::RowVectorXd velocity = key_speed(segment + end) *
                                        (d.velocity[0] * p[end] + d.velocity[1] * p[1 + end] + d.velocity[2] * p[2 + end]);
    const Eigen::RowVectorXd acceleration =
        d.acceleration[0] * p[end] + d.acceleration[1] * p[1 + end] + d.acceleration[2] * p[2 + end];
    blended.array() += (share * (length * h[2 + end] * velocity.transpose().array() +
                                 length * length * h[4 + end] * acceleration.transpose().array())).transpose();
  }
  return blended.transpose();
}

RowMatrix KeyframeSequence::blend(const std::vector<double>& parameters, const Eigen::Ref<const RowMatrix>& values,
                                  int group, double still_ratio) const {
  RowMatrix rows(static_cast<Eigen::Index>(parameters.size()), values.cols());
  for (std::size_t f = 0; f < parameters.size(); ++f) {
    rows.row(static_cast<Eigen::Index>(f)) = blend(parameters[f], values, group, still_ratio).transpose();
  }
  return rows;
}

RowMatrix KeyframeSequence::weights(const std::vector<double>& parameters) const {
  RowMatrix rows(static_cast<Eigen::Index>(parameters.size()), keyframe_count_);
  for (std::size_t f = 0; f < parameters.size(); ++f) rows.row(static_cast<Eigen::Index>(f)) = weights(parameters[f]).transpose();
  return rows;
}

std::vector<double> KeyframeSequence::parameters_per_segment(int frames_per_segment) const {
  require_count(frames_per_segment, "frames_per_segment");
  std::vector<double> parameters;
  for (int segment = 0; segment < segment_count(); ++segment) {
    for (int k = 0; k < frames_per_segment; ++k) parameters.push_back(segment + static_cast<double>(k) / frames_per_segment);
  }
  if (!closed_) parameters.push_back(segment_count());
  return parameters;
}

std::vector<double> KeyframeSequence::sample_parameters(int count) const {
  require_count(count, "count");
  const int segments = segment_count();
  const int steps = closed_ ? count : count - 1;
  std::vector<double> parameters(count, 0.0);
  if (!even_) {
    std::vector<double> times(count);
    const double start = key_times_.front(), span = key_times_.back() - start;
    for (int f = 0; f < count; ++f) times[f] = f > 0 && f == steps ? key_times_.back() : start + span * f / std::max(steps, 1);
    return parameters_at_times(times);
  }
  if (steps < segments || steps % segments == 0) {
    for (int f = 1; f < count; ++f) parameters[f] = std::min<double>(segments, static_cast<double>(segments) * f / steps);
    return parameters;
  }
  // Key j on frame round(j steps / segments), so that every key is a frame; between keys, s follows the
  // cubic spline through those (frame, key) points, natural at an open sequence's ends and periodic round
  // a closed one: the least bent curve through them, so that the speed changes smoothly.
  const int N = segments;
  std::vector<double> knots(N + 1);
  for (int j = 0; j <= N; ++j) knots[j] = std::round(static_cast<double>(j) * steps / N);
  auto gap = [&](int j) { return knots[(j + N) % N + 1] - knots[(j + N) % N]; };  // frames of segment j
  // Second derivatives at the knots: h_{j-1} M_{j-1} + 2 (h_{j-1} + h_j) M_j + h_j M_{j+1} = 6 (1 / h_j - 1 / h_{j-1}).
  const int unknowns = closed_ ? N : N + 1;
  Eigen::MatrixXd system = Eigen::MatrixXd::Zero(unknowns, unknowns);
  Eigen::VectorXd right = Eigen::VectorXd::Zero(unknowns);
  for (int j = 0; j < unknowns; ++j) {
    if (!closed_ && (j == 0 || j == N)) {
      system(j, j) = 1.0;  // natural ends
      continue;
    }
    system(j, (j - 1 + unknowns) % unknowns) += gap(j - 1);
    system(j, j) += 2.0 * (gap(j - 1) + gap(j));
    system(j, (j + 1) % unknowns) += gap(j);
    right[j] = 6.0 * (1.0 / gap(j) - 1.0 / gap(j - 1));
  }
  const Eigen::VectorXd bends = system.partialPivLu().solve(right);
  auto bend = [&](int j) { return bends[j % unknowns]; };
  int segment = 0;
  for (int f = 1; f < count; ++f) {
    while (segment + 1 < N && f >= knots[segment + 1]) ++segment;
    const double h = gap(segment), before = f - knots[segment], after = knots[segment + 1] - f;
    const double value = bend(segment) * after * after * after / (6 * h) + bend(segment + 1) * before * before * before / (6 * h) +
                         (segment - bend(segment) * h * h / 6) * after / h + (segment + 1 - bend(segment + 1) * h * h / 6) * before / h;
    parameters[f] = before == 0.0 ? segment : std::min<double>(N, value);
  }
  return parameters;
}

std::vector<double> KeyframeSequence::sample_parameters(int count, const Eigen::Ref<const Eigen::MatrixXd>& metric,
                                                        int resolution) const {
  require_count(count, "count");
  require_count(resolution, "resolution");
  std::vector<double> knots;
  for (int segment = 0; segment < segment_count(); ++segment) {
    for (int k = 0; k < resolution; ++k) knots.push_back(segment + static_cast<double>(k) / resolution);
  }
  knots.push_back(segment_count());
  RowMatrix along = weights(knots);
  // A hold stands at its key (blend() stays there): it has no length, where its weights swing.
  for (std::size_t j = 0; j + 1 < knots.size(); ++j) {
    const auto [from, to] = segment_keys(knots[j]);
    if (from == to) along.row(static_cast<Eigen::Index>(j)) = Eigen::RowVectorXd::Unit(keyframe_count_, from);
  }
  return equal_length_parameters(knots, along, metric, count, !closed_);
}

std::vector<double> equal_length_parameters(const std::vector<double>& knots, const Eigen::Ref<const RowMatrix>& weights,
                                            const Eigen::Ref<const Eigen::MatrixXd>& metric, int count,
                                            bool include_end) {
  require_count(count, "count");
  const Eigen::Index n = weights.cols();
  if (knots.size() < 2 || weights.rows() != static_cast<Eigen::Index>(knots.size())) {
    throw std::invalid_argument("need at least 2 knots and one weight row per knot, got " + std::to_string(knots.size()) +
                                " knots and " + std::to_string(weights.rows()) + " rows");
  }
  if (metric.rows() != n || metric.cols() != n) {
    throw std::invalid_argument("metric must be " + std::to_string(n) + " x " + std::to_string(n) + ", got " +
                                std::to_string(metric.rows()) + " x " + std::to_string(metric.cols()));
  }
  if (!metric.allFinite() || !weights.allFinite()) throw std::invalid_argument("metric or weights hold NaN or infinity");
  std::vector<double> cumulative(knots.size(), 0.0);
  for (std::size_t j = 1; j < knots.size(); ++j) {
    const Eigen::RowVectorXd step = weights.row(static_cast<Eigen::Index>(j)) - weights.row(static_cast<Eigen::Index>(j - 1));
    cumulative[j] = cumulative[j - 1] + std::sqrt(std::max(0.0, step.dot(step * metric)));
  }
  const double start = knots.front(), end = knots.back(), total = cumulative.back();
  const int steps = include_end ? count - 1 : count;
  std::vector<double> parameters(count, start);
  for (int f = 1; f < count; ++f) {
    const double fraction = static_cast<double>(f) / steps;
    if (!(total > 0.0)) {
      parameters[f] = start + fraction * (end - start);
      continue;
    }
    const double target = fraction * total;
    const auto above = std::lower_bound(cumulative.begin(), cumulative.end(), target);
    const std::size_t j = std::clamp<std::size_t>(static_cast<std::size_t>(above - cumulative.begin()), 1, knots.size() - 1);
    const double chord = cumulative[j] - cumulative[j - 1];
    const double within = chord > 0.0 ? (target - cumulative[j - 1]) / chord : 0.0;
    parameters[f] = std::min(end, knots[j - 1] + std::clamp(within, 0.0, 1.0) * (knots[j] - knots[j - 1]));
  }
  return parameters;
}

}  // namespace shape_manifold
