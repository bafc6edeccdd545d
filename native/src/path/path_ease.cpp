#include "shape_manifold/path_ease.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace shape_manifold {
namespace {

// The ease of a first segment: e(0) = 0, e'(0) = 0, e(1) = 1, e'(1) = 1, e''(1) = 0.
double ease_in(double s) { return s * s * (3.0 - 3.0 * s + s * s); }

// One segment eased in and out: e(0) = 0, e(1) = 1, e'(0) = e'(1) = 0.
double ease_in_out(double s) { return s * s * (3.0 - 2.0 * s); }

}  // namespace

std::vector<double> ease_path_ends(const std::vector<double>& parameters, int segment_count) {
  if (segment_count < 1) {
    throw std::invalid_argument("an eased path needs at least 1 segment, got " + std::to_string(segment_count));
  }
  const double end = segment_count;
  std::vector<double> eased;
  eased.reserve(parameters.size());
  for (std::size_t f = 0; f < parameters.size(); ++f) {
    const double s = parameters[f];
    if (!(std::isfinite(s) && s >= 0.0 && s <= end)) {
      throw std::invalid_argument("parameter " + std::to_string(f) + " is " + std::to_string(s) +
                                  ", outside the path's [0, " + std::to_string(segment_count) + "]");
    }
    if (segment_count == 1) eased.push_back(ease_in_out(s));
    else if (s < 1.0) eased.push_back(ease_in(s));
    else if (s > end - 1.0) eased.push_back(end - ease_in(end - s));
    else eased.push_back(s);
  }
  return eased;
}

}  // namespace shape_manifold
