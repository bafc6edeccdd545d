#pragma once
/// @file keyframe_sequence.h
/// Keyframes visited in an order the artist gives (rest, contact, passing, ...): the in-between of
/// two consecutive keys is made from those two keys and their neighbours in the sequence only, never
/// from keys elsewhere in the list, whatever the 2D layout of the keys. The weights over the keyframes
/// are a C2 interpolating scheme with local support: on segment i (from key order[i] to
/// order[i + 1]) a quintic Hermite curve in time whose velocity at each key is the slope of the parabola
/// through it and its neighbours at their times, tending to the secant from the key before to the key
/// after as their gaps differ, and whose acceleration is the change of the chords' slopes over half the
/// time between the neighbours (for keys a frame apart, the central differences of Catmull-Rom and the
/// central second differences), so only order[i - 1] .. order[i + 2] carry weight and value, velocity
/// and acceleration agree at every key from both sides, keys at uneven times of a motion at constant
/// speed give it at constant speed, and a short gap next to a long one sends no segment far past its keys. blend() applies the same curve to each value on its own, with the velocity
/// and acceleration of what two consecutive keys agree on taken down, so that it stays still.

#include "shape_manifold/mesh_features.h"  // RowMatrix

#include <Eigen/Core>

#include <array>
#include <utility>
#include <vector>

namespace shape_manifold {

/// An ordered visit of keyframes, open or closed (a cycle such as a walk).
///
/// Parameter: s in [0, segment_count()]; key order[i] sits at s = i (its weight there is exactly 1),
/// segment i covers [i, i + 1], in equal steps of time from key_times()[i] to key_times()[i + 1]
/// (parameters_at_times()). Open sequences have natural ends (no acceleration at the first and last
/// key: the missing neighbour is extrapolated linearly); closed ones run from the last key back to the
/// first and are C2 at the seam too. A key may appear several times; twice in a row it is a hold: blend()
/// stays at its values over that segment (nothing changes there, so nothing moves) and the segments on
/// either side ease into and out of it (weights() alone overshoot there).
class KeyframeSequence {
 public:
  /// @param keyframe_count n, the number of keyframes the weights run over (n >= 1).
  /// @param order indices into the keyframes in visiting order, at least 2, each in [0, n); when closed,
  ///        the last not equal to the first (the sequence returns to it by itself).
  /// @param key_times the time of each key in order (frames, seconds: any unit), increasing, with a closed
  ///        sequence's last entry the time it is back at its first key (so order.size() + 1 entries; open:
  ///        order.size()). Empty: key i at time i, segments of equal duration.
  /// @throws std::invalid_argument naming the offending entry.
  KeyframeSequence(int keyframe_count, std::vector<int> order, bool closed = false, std::vector<double> key_times = {});

  /// Number of keyframes n the weights run over.
  int keyframe_count() const { return keyframe_count_; }
  /// The keyframe indices in visiting order.
  const std::vector<int>& order() const { return order_; }
  /// Whether the sequence runs from its last key back to its first.
  bool closed() const { return closed_; }
  /// The time of each key, segment_count() + 1 entries (the last a closed sequence's return to its first).
  const std::vector<double>& key_times() const { return key_times_; }
  /// This sequence with each key's velocity lengthened, where the sequence turns there, to the speed of
  /// its two chords (each weighed as the velocity weighs it) under `metric` (n x n, symmetric positive
  /// semi-definite: sqrt(d^T G d) the length of a step d of the weights), by at most `largest_scale`: the
  /// central difference of a turning sequence is shorter than its chords, and the motion would slow at
  /// every key and rush between. Keys where it does not turn keep their velocity, and so do keys where it
  /// goes back the way it came (an extreme of the motion, where it should come to rest): the lengthening
  /// is whole up to a turn of 150 degrees between the chords and fades to none at 180. The curve stays C2
  /// and interpolating, with the same keys. @throws std::invalid_argument for a metric of another size or
  /// a non-finite entry, or largest_scale < 1.
  KeyframeSequence with_even_speed(const Eigen::Ref<const Eigen::MatrixXd>& metric, double largest_scale = 2.0) const;
  /// Parameters s of `times` (each in [key_times().front(), key_times().back()]): key i's time gives s = i,
  /// times within a segment s in proportion. @throws std::invalid_argument for a time outside or not finite.
  std::vector<double> parameters_at_times(const std::vector<double>& times) const;
  /// Number of segments: order().size() - 1 when open, order().size() when closed.
  int segment_count() const;
  /// The keyframes (from, to) at the ends of the segment holding parameter s (the last segment at its
  /// end). @throws std::invalid_argument if s is not a finite number in [0, segment_count()].
  std::pair<int, int> segment_keys(double parameter) const;
  /// The keyframes that weights() and blend() read at s, in increasing order: the segment's two keys and
  /// their neighbours in the order (those an open end extrapolates from, past it). Every other keyframe's
  /// weight is 0 there and its values do not matter. @throws std::invalid_argument as segment_keys().
  std::vector<int> keys_read(double parameter) const;

  /// n weights (sum 1) at parameter s: non-zero only on order[i - 1] .. order[i + 2] for s in segment i.
  /// @throws std::invalid_argument if s is not a finite number in [0, segment_count()].
  Eigen::VectorXd weights(double parameter) const;
  /// m x n weights, row f at parameters[f]. @throws std::invalid_argument as weights().
  RowMatrix weights(const std::vector<double>& parameters) const;

  /// Default still_ratio of blend().
  static constexpr double kStillRatio = 0.005;

  /// The keyframes' `values` (n x D, row j keyframe j's) blended along the sequence at s, each group of
  /// `group` consecutive columns on its own (1: a length or an angle; 3: a vertex's coordinates, whose
  /// change is measured as a distance, so that the blend turns with the keys): weights(s) applied to the
  /// group, except where at one of the segment's keys the group changes over one of the key's two
  /// segments by less than `still_ratio` times its change over the other (a part that two consecutive
  /// keys agree on, as a face rig's keys leave the mouth to one key and the brows to another): there its
  /// velocity and acceleration at that key keep the share 1 - (1 - q)^2 of q = smaller change over
  /// still_ratio times the larger, 0 for no change, rising smoothly to 1 at q = 1 (with a still_ratio
  /// near 0.3, a key's falloff, a change fading to 0 across the mesh, then blends without a crease).
  /// So what two consecutive keys agree on stays at that value between them, instead of leaning
  /// towards the next key's; the blend stays C2 and interpolating, and depends on the same keys as
  /// weights(s). A still_ratio of 0 gives weights(s) applied to every column.
  /// @throws std::invalid_argument if s is outside [0, segment_count()], values is not n x D or has a
  ///         non-finite entry, group is not a positive divisor of D, or still_ratio is negative or not finite.
  Eigen::VectorXd blend(double parameter, const Eigen::Ref<const RowMatrix>& values, int group = 1,
                        double still_ratio = kStillRatio) const;
  /// m x D: row f the blend at parameters[f]. @throws std::invalid_argument as blend().
  RowMatrix blend(const std::vector<double>& parameters, const Eigen::Ref<const RowMatrix>& values, int group = 1,
                  double still_ratio = kStillRatio) const;

  /// `frames_per_segment` equal steps per segment (plus the last key of an open sequence): key order[i]
  /// is exactly sample i * frames_per_segment. @throws std::invalid_argument if frames_per_segment < 1.
  std::vector<double> parameters_per_segment(int frames_per_segment) const;
  /// `count` parameters from the first key to the end (open: the last key included; closed: one step
  /// short of the first key, so that the samples loop cleanly), in equal steps of time. Where the keys'
  /// segments are of equal duration, so far as every key can be a sample: where the steps do not divide
  /// into the segments, key j is sample round(j steps / segments) and s runs between the keys along the
  /// cubic spline through those points (natural at an open sequence's ends, periodic round a closed one),
  /// so that the speed changes smoothly; fewer steps than segments: equal steps of s.
  /// @throws std::invalid_argument if count < 1.
  std::vector<double> sample_parameters(int count) const;
  /// As sample_parameters(count), in equal steps of the length of the weight curve under `metric`:
  /// integral of sqrt(c'(s)^T G c'(s)) ds, measured over `resolution` chords per segment. With G the
  /// Gram matrix of the keyframes' features, equal steps of shape change; with G = P P^T of their
  /// domain points, equal steps of the drawn curve's arc length. A hold (a key twice in a row) has no
  /// length, so it gets no samples inside. A curve of length 0 falls back to equal steps of s.
  /// @param metric n x n symmetric positive semi-definite. @throws std::invalid_argument on a wrong
  ///        size, a non-finite entry, count < 1 or resolution < 1.
  std::vector<double> sample_parameters(int count, const Eigen::Ref<const Eigen::MatrixXd>& metric,
                                        int resolution = 64) const;

 private:
  // Segment of parameter s and s's position within it (throws as weights()).
  std::pair<int, double> locate(double parameter) const;
  // Scale of the velocity at sequence position p (with_even_speed(); 1 past an open end).
  double key_speed(int position) const;
  // Duration of segment j, also of the segments an open end extrapolates (as its end segment) and, closed,
  // round the cycle.
  double gap(int segment) const;
  // Key terms (keyframe, coefficient) of sequence position p, one or, past an open end, the two of
  // its linear extrapolation; the second has coefficient 0 when unused.
  std::array<std::pair<int, double>, 2> position_terms(int position) const;
  // Row of `values` at sequence position p (extrapolated past an open end).
  Eigen::RowVectorXd position_row(int position, const Eigen::Ref<const RowMatrix>& values) const;

  int keyframe_count_;
  std::vector<int> order_;
  bool closed_;
  std::vector<double> key_times_;
  bool even_ = true;  // all segments of one duration
  std::vector<double> key_speeds_;  // velocity scale of each key in order (with_even_speed()); empty: all 1
};

/// `count` parameters in [0, end] in equal steps of the length of a tabulated weight curve: `knots`
/// (k, increasing from 0 to end) with `weights` (k x n, row j the weights at knots[j]), length
/// measured along the chords as sqrt(d^T G d) of each step d between rows, inverted linearly within
/// a chord. include_end: the last parameter is `end` (open paths) or one step short of it (closed).
/// A curve of length 0 gives equal steps of the parameter.
/// @throws std::invalid_argument on mismatched sizes, a non-finite entry, fewer than 2 knots or count < 1.
std::vector<double> equal_length_parameters(const std::vector<double>& knots, const Eigen::Ref<const RowMatrix>& weights,
                                            const Eigen::Ref<const Eigen::MatrixXd>& metric, int count,
                                            bool include_end);

}  // namespace shape_manifold
