#include "manifold/feature_blend.h"

#include <algorithm>

namespace shape_manifold::detail {
namespace {

// Fraction of each tangent length of the convex blend that the blend must keep.
constexpr double kKeptTangent = 0.5;

// Largest a in [0, 1] with x(a) = (1 - a) x_convex + a x_linear >= kKeptTangent x_convex.
double kept_fraction(double x_convex, double x_linear) {
  const double bound = kKeptTangent * x_convex;
  if (x_linear >= bound) return 1.0;
  const double drop = x_convex - x_linear;  // positive unless the convex blend's triangle is itself flat
  return drop > 0.0 ? std::clamp((x_convex - bound) / drop, 0.0, 1.0) : 0.0;
}

// Largest a in [0, 1] such that moving triangle `edges` from the convex blend's lengths a of the way
// to `lengths` keeps every tangent length (semi-perimeter minus a side) at kKeptTangent of the convex
// blend's: each is linear in a.
double triangle_fraction(const Eigen::VectorXd& convex_lengths, const Eigen::VectorXd& lengths,
                         const Eigen::Ref<const Eigen::RowVector3i>& edges) {
  const double half_convex = 0.5 * (convex_lengths[edges[0]] + convex_lengths[edges[1]] + convex_lengths[edges[2]]);
  const double half = 0.5 * (lengths[edges[0]] + lengths[edges[1]] + lengths[edges[2]]);
  double fraction = 1.0;
  for (int edge : edges) fraction = std::min(fraction, kept_fraction(half_convex - convex_lengths[edge], half - lengths[edge]));
  return fraction;
}

// Passes over the triangles that blend() makes at most.
constexpr int kMaxPasses = 16;

}  // namespace

FeatureBlend::FeatureBlend(const MeshTopology& topology, const RowMatrix& features)
    : triangle_edges_(topology.triangle_edges()), features_(features) {}

Eigen::VectorXd FeatureBlend::blend(const Eigen::Ref<const Eigen::VectorXd>& weights) const {
  Eigen::VectorXd linear = features_.transpose() * weights;
  if (weights.minCoeff() >= 0.0) return linear;
  const Eigen::VectorXd positive = weights.cwiseMax(0.0);
  const Eigen::VectorXd convex = features_.transpose() * (positive / positive.sum());
  const Eigen::Index E = features_.cols() / 2;
  const Eigen::VectorXd convex_lengths = convex.tail(E), change = linear.tail(E) - convex_lengths;
  // kept[e]: how much of the linear blend's change edge e keeps. First the largest share that each
  // triangle could keep uniformly, an edge taking the smaller of its two triangles'; then, where a
  // triangle whose edges keep different shares still breaks the margin, its shares scaled down
  // together, until none does (or kMaxPasses: the reconstruction repairs what is left).
  Eigen::VectorXd kept = Eigen::VectorXd::Ones(E);
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    const Eigen::VectorXd lengths = convex_lengths + kept.cwiseProduct(change);
    Eigen::VectorXd scaled = kept;
    bool broken = false;
    for (Eigen::Index t = 0; t < triangle_edges_.rows(); ++t) {
      const auto edges = triangle_edges_.row(t);
      const double fraction = triangle_fraction(convex_lengths, lengths, edges);
      if (fraction >= 1.0) continue;
      broken = true;
      for (int edge : edges) scaled[edge] = std::min(scaled[edge], fraction * kept[edge]);
    }
    kept = scaled;
    if (!broken) break;
  }
  for (Eigen::Index e = 0; e < E; ++e) {
    for (Eigen::Index row : {e, E + e}) linear[row] = convex[row] + kept[e] * (linear[row] - convex[row]);
  }
  return linear;
}

RowMatrix FeatureBlend::blend_rows(const Eigen::Ref<const RowMatrix>& weights) const {
  RowMatrix rows(weights.rows(), features_.cols());
  for (Eigen::Index f = 0; f < weights.rows(); ++f) rows.row(f) = blend(weights.row(f).transpose()).transpose();
  return rows;
}

}  // namespace shape_manifold::detail
