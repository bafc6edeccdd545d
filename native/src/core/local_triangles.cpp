#include "core/local_triangles.h"

#include "shape_manifold/mesh_features.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace shape_manifold::detail {

void check_target_features(const Eigen::Ref<const Eigen::VectorXd>& features, int edge_count) {
  if (features.size() != 2 * static_cast<Eigen::Index>(edge_count)) {
    throw std::invalid_argument("feature vector has " + std::to_string(features.size()) + " entries; the mesh needs " +
                                std::to_string(2 * edge_count) + " (angle and length of each edge)");
  }
  if (!features.allFinite()) throw std::invalid_argument("feature vector holds a NaN or infinite value");
  Eigen::Index edge = 0;
  const double shortest = edge_count == 0 ? 0.0 : features.tail(edge_count).minCoeff(&edge);
  if (shortest < 0.0) {
    std::ostringstream message;
    message << "feature vector entry " << edge_count + edge << " (the target length of edge " << edge << ") is "
            << shortest << "; lengths must be >= 0";
    throw std::invalid_argument(message.str());
  }
  const double longest = edge_count == 0 ? 0.0 : features.tail(edge_count).maxCoeff(&edge);
  if (longest > kLargestCoordinate) {
    std::ostringstream message;
    message << "feature vector entry " << edge_count + edge << " (the target length of edge " << edge << ") is "
            << longest << ", too large to compute with (above " << kLargestCoordinate << ")";
    throw std::invalid_argument(message.str());
  }
}

Eigen::VectorXd floored_lengths(const Eigen::Ref<const Eigen::VectorXd>& lengths) {
  const double mean = lengths.size() ? lengths.cwiseAbs().mean() : 1.0;
  const double floor = 1e-6 * (mean > 0.0 ? mean : 1.0);
  return lengths.cwiseMax(floor);
}

LocalTriangles build_local_triangles(const MeshTopology& topology, const Eigen::Ref<const Eigen::VectorXd>& lengths,
                                     double min_relative_height) {
  const Eigen::VectorXd sides = floored_lengths(lengths);
  const auto& triangle_edges = topology.triangle_edges();
  const int T = topology.triangle_count();
  LocalTriangles local;
  local.corners.resize(T, 6);
  local.areas.resize(T);
  for (int t = 0; t < T; ++t) {
    const double l[3] = {sides[triangle_edges(t, 0)], sides[triangle_edges(t, 1)], sides[triangle_edges(t, 2)]};
    const int m = static_cast<int>(std::max_element(l, l + 3) - l);  // side m: corner m -> corner m + 1
    const double base = l[m];
    const double to_first = l[(m + 2) % 3];   // corner m + 2 -> corner m
    const double to_second = l[(m + 1) % 3];  // corner m + 1 -> corner m + 2
    double x = (base * base + to_first * to_first - to_second * to_second) / (2.0 * base);
    const double height_squared = to_first * to_first - x * x;
    const double min_height = min_relative_height * base;
    double y;
    if (height_squared < min_height * min_height) {
      y = min_height;  // repair: the thinnest admissible triangle with the same base
      x = std::clamp(x, 0.0, base);
      ++local.repaired_count;
    } else {
      y = std::sqrt(height_squared);
    }
    const int a = m, b = (m + 1) % 3, c = (m + 2) % 3;
    local.corners(t, 2 * a) = 0.0;
    local.corners(t, 2 * a + 1) = 0.0;
    local.corners(t, 2 * b) = base;
    local.corners(t, 2 * b + 1) = 0.0;
    local.corners(t, 2 * c) = x;
    local.corners(t, 2 * c + 1) = y;
    local.areas[t] = 0.5 * base * y;
  }
  return local;
}

}  // namespace shape_manifold::detail
