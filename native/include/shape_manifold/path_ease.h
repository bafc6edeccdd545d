#pragma once
/// @file path_ease.h
/// Retiming of an open path's frames so that its motion starts from rest and comes to rest, as an
/// animator's eased first and last keys do, while every key keeps its frame.

#include <vector>

namespace shape_manifold {

/// The frames' parameters `parameters` of an open path of `segment_count` segments (a KeyframeSequence or
/// an InterpolatingSpline: key i at s = i) mapped through an ease of its ends: s -> e(s), the identity
/// from s = 1 to segment_count - 1, on the first segment e(s) = 3 s^2 - 3 s^3 + s^4 (and its mirror
/// image on the last), which has no velocity at s = 0 and meets the identity at s = 1 with the same
/// value, velocity and acceleration; one segment alone eases in and out as 3 s^2 - 2 s^3. So every key
/// stays at its frame, the motion stays C2 where the frames were, and it starts
/// and stops at rest; the first and last segments run up to 1.25 (one segment 1.5) times as fast at
/// their middle, to arrive on time.
/// @throws std::invalid_argument if segment_count < 1 or a parameter is not a finite number in
///         [0, segment_count].
std::vector<double> ease_path_ends(const std::vector<double>& parameters, int segment_count);

}  // namespace shape_manifold
