#include "manifold/feature_blend.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <limits>

namespace shape_manifold::detail {
namespace {

// Shares of the convex blend's tangent lengths: the barrier keeps every tangent above kFloorTangent of
// it and is 0 from kFreeTangent up.
constexpr double kFloorTangent = 0.5;
constexpr double kFreeTangent = 0.75;
// Newton starts from shares that keep every tangent above this share (between the two above), pulled
// towards kFreeTangent.
constexpr double kStartTangent = 0.625;
// Slack of each margin in units of the triangle's convex perimeter, so that a triangle degenerate in
// every key of positive weight (a tangent length of 0) still has room.
constexpr double kSlack = 1e-6;
// Least weight of an edge's share, as a fraction of its convex length: keeps the problem strictly
// convex where a length hardly changes.
constexpr double kLengthScale = 1e-3;
// Newton's stopping test (decrement below this fraction of the sum of the free edges' weights) and limits.
constexpr double kTolerance = 1e-12;
constexpr int kMaxNewtonSteps = 400;
constexpr int kMaxGrowth = 20;
constexpr int kMaxStartPasses = 64;
// A step that lowers the objective by less than this fraction of it ends the search.
constexpr double kStall = 1e-14;

using TriangleEdges = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

// Tangent lengths (semi-perimeter minus each side) of triangle t of `lengths`.
Eigen::Vector3d tangents(const TriangleEdges& triangle_edges, const Eigen::VectorXd& lengths, Eigen::Index t) {
  const Eigen::Vector3d l(lengths[triangle_edges(t, 0)], lengths[triangle_edges(t, 1)], lengths[triangle_edges(t, 2)]);
  return Eigen::Vector3d::Constant(0.5 * l.sum()) - l;
}

// The barrier -log r + (r - 1) - (r - 1)^2 / 2 for r < 1, else 0: convex, C2 at r = 1, infinite at 0.
struct Barrier {
  double value, slope, curvature;
};
Barrier barrier(double r) {
  if (r >= 1.0) return {0.0, 0.0, 0.0};
  return {-std::log(r) + (r - 1.0) - 0.5 * (r - 1.0) * (r - 1.0), -1.0 / r + 1.0 - (r - 1.0), 1.0 / (r * r) - 1.0};
}

// Largest a in [0, 1] with (1 - a) x_convex + a x_linear >= share x_convex.
double kept_fraction(double x_convex, double x_linear, double share) {
  const double bound = share * x_convex;
  if (x_linear >= bound) return 1.0;
  const double drop = x_convex - x_linear;
  return drop > 0.0 ? std::clamp((x_convex - bound) / drop, 0.0, 1.0) : 0.0;
}

// One blend's share problem: edges' shares k (#E) of the change (lengths `change`, angles
// `angle_change`) from the convex blend's `convex_lengths`, of which `free` edges move.
class SharePull {
 public:
  SharePull(const TriangleEdges& triangle_edges, const std::vector<int>& edge_triangle_start,
            const std::vector<int>& edge_triangle_list, const Eigen::VectorXd& convex_lengths, const Eigen::VectorXd& change,
            const Eigen::VectorXd& angle_change)
      : triangle_edges_(triangle_edges), start_(edge_triangle_start), list_(edge_triangle_list),
        convex_(convex_lengths), change_(change) {
    const Eigen::Index T = triangle_edges.rows();
    floor_.resize(T, 3);
    width_.resize(T, 3);
    for (Eigen::Index t = 0; t < T; ++t) {
      const Eigen::Vector3d x = tangents(triangle_edges, convex_lengths, t);
      const double slack = kSlack * 2.0 * x.sum();  // the tangents sum to the semi-perimeter
      floor_.row(t) = (kFloorTangent * x.array() - slack).transpose();
      width_.row(t) = ((kFreeTangent - kFloorTangent) * x.array() + slack).transpose();
    }
    // q_e: the squares of the length change and of the angle change times the length (a distance)
    weight_ = change.cwiseAbs2() + convex_lengths.cwiseProduct(angle_change).cwiseAbs2() +
              (kLengthScale * convex_lengths).cwiseAbs2();
  }

  // The shares (#E): 1 wherever every triangle keeps kFreeTangent of the convex blend's tangents.
  Eigen::VectorXd solve() {
    shares_ = feasible_start();
    free_.assign(shares_.size(), false);
    for (Eigen::Index e = 0; e < shares_.size(); ++e) free_[e] = shares_[e] < 1.0 && change_[e] != 0.0;
    for (Eigen::Index e = 0; e < shares_.size(); ++e) {
      if (shares_[e] < 1.0 && change_[e] == 0.0) shares_[e] = 1.0;  // its share moves no length
    }
    for (Eigen::Index t = 0; t < triangle_edges_.rows(); ++t) {  // and every edge under the barrier
      const Eigen::Vector3d x = tangents_at(shares_, t);
      if (ratio(t, 0, x) >= 1.0 && ratio(t, 1, x) >= 1.0 && ratio(t, 2, x) >= 1.0) continue;
      for (int j = 0; j < 3; ++j) free_[triangle_edges_(t, j)] = change_[triangle_edges_(t, j)] != 0.0;
    }
    for (int growth = 0; growth < kMaxGrowth; ++growth) {
      index_free();
      if (free_index_.empty()) break;
      newton();
      if (!grow(growth + 1)) break;
    }
    return shares_;
  }

 private:
  double ratio(Eigen::Index t, int corner, const Eigen::Vector3d& x) const {
    return (x[corner] - floor_(t, corner)) / width_(t, corner);
  }
  Eigen::Vector3d tangents_at(const Eigen::VectorXd& shares, Eigen::Index t) const {
    Eigen::Vector3d l;
    for (int j = 0; j < 3; ++j) {
      const int e = triangle_edges_(t, j);
      l[j] = convex_[e] + shares[e] * change_[e];
    }
    return Eigen::Vector3d::Constant(0.5 * l.sum()) - l;
  }

  // Shares with every tangent at kStartTangent of the convex blend's or more: triangles' uniform pulls
  // towards kFreeTangent, an edge taking the least of its triangles', repeated; if that does not
  // settle, all scaled by the least fraction.
  Eigen::VectorXd feasible_start() const {
    const Eigen::Index T = triangle_edges_.rows();
    Eigen::VectorXd shares = Eigen::VectorXd::Ones(convex_.size());
    std::vector<double> fraction(T, 1.0);  // of each triangle at the shares it last saw
    std::vector<Eigen::Index> pending(T);  // the triangles whose shares changed in the last pass
    for (Eigen::Index t = 0; t < T; ++t) pending[t] = t;
    std::vector<int> queued(T, 0);
    for (int pass = 1; pass <= kMaxStartPasses + 1; ++pass) {
      Eigen::VectorXd scaled = shares;
      std::vector<int> changed;
      for (Eigen::Index t : pending) {
        const Eigen::Vector3d x_convex = tangents(triangle_edges_, convex_, t), x = tangents_at(shares, t);
        bool settled = true;
        fraction[t] = 1.0;
        for (int i = 0; i < 3; ++i) {
          settled = settled && x[i] >= kStartTangent * x_convex[i];
          fraction[t] = std::min(fraction[t], kept_fraction(x_convex[i], x[i], kFreeTangent));
        }
        if (settled) continue;
        for (int j = 0; j < 3; ++j) {
          const int e = triangle_edges_(t, j);
          const double share = fraction[t] * shares[e];
          if (share >= scaled[e]) continue;
          if (scaled[e] == shares[e]) changed.push_back(e);
          scaled[e] = share;
        }
      }
      if (changed.empty()) break;
      if (pass == kMaxStartPasses + 1) return *std::min_element(fraction.begin(), fraction.end()) * shares;
      shares = scaled;
      pending.clear();
      for (int e : changed) {
        for (int i = start_[e]; i < start_[e + 1]; ++i) {
          if (queued[list_[i]] != pass) queued[list_[i]] = pass, pending.push_back(list_[i]);
        }
      }
    }
    return shares;
  }

  // free_index_ (the free edges) and free_position_ (each edge's place among them, -1 if fixed);
  // triangles_, the triangles that touch a free edge, and their barrier weights.
  void index_free() {
    free_index_.clear();
    free_position_.assign(shares_.size(), -1);
    for (Eigen::Index e = 0; e < shares_.size(); ++e) {
      if (!free_[e]) continue;
      free_position_[e] = static_cast<int>(free_index_.size());
      free_index_.push_back(static_cast<int>(e));
    }
    std::vector<char> touched(triangle_edges_.rows(), 0);
    triangles_.clear();
    for (int e : free_index_) {
      for (int i = start_[e]; i < start_[e + 1]; ++i) {
        if (!touched[list_[i]]) touched[list_[i]] = 1, triangles_.push_back(list_[i]);
      }
    }
    triangle_weight_.resize(triangles_.size());
    for (size_t i = 0; i < triangles_.size(); ++i) {
      const Eigen::Index t = triangles_[i];
      triangle_weight_[i] = weight_[triangle_edges_(t, 0)] + weight_[triangle_edges_(t, 1)] + weight_[triangle_edges_(t, 2)];
    }
  }

  // The objective over the free edges and their triangles; infinity where a tangent reaches its floor.
  double objective(const Eigen::VectorXd& shares) const {
    double value = 0.0;
    for (int e : free_index_) value += weight_[e] * (1.0 - shares[e]) * (1.0 - shares[e]);
    for (size_t i = 0; i < triangles_.size(); ++i) {
      const Eigen::Index t = triangles_[i];
      const Eigen::Vector3d x = tangents_at(shares, t);
      for (int corner = 0; corner < 3; ++corner) {
        const double r = ratio(t, corner, x);
        if (!(r > 0.0)) return std::numeric_limits<double>::infinity();
        value += triangle_weight_[i] * barrier(r).value;
      }
    }
    return value;
  }

  // Gradient (free edges) and Hessian triplets of the objective at shares_.
  void derivatives(Eigen::VectorXd& gradient, std::vector<Eigen::Triplet<double>>& hessian) const {
    const Eigen::Index F = static_cast<Eigen::Index>(free_index_.size());
    gradient.resize(F);
    hessian.clear();
    for (Eigen::Index f = 0; f < F; ++f) {
      const int e = free_index_[f];
      gradient[f] = -2.0 * weight_[e] * (1.0 - shares_[e]);
      hessian.emplace_back(f, f, 2.0 * weight_[e]);
    }
    for (size_t i = 0; i < triangles_.size(); ++i) {
      const Eigen::Index t = triangles_[i];
      const Eigen::Vector3d x = tangents_at(shares_, t);
      for (int corner = 0; corner < 3; ++corner) {
        const Barrier b = barrier(ratio(t, corner, x));
        if (b.curvature == 0.0 && b.slope == 0.0) continue;
        // d r / d k_j = (1/2 - [j == corner]) change_j / width
        Eigen::Vector3d slope;
        for (int j = 0; j < 3; ++j) {
          slope[j] = ((j == corner ? -0.5 : 0.5) * change_[triangle_edges_(t, j)]) / width_(t, corner);
        }
        for (int j = 0; j < 3; ++j) {
          const int fj = free_position_[triangle_edges_(t, j)];
          if (fj < 0) continue;
          gradient[fj] += triangle_weight_[i] * b.slope * slope[j];
          for (int l = 0; l < 3; ++l) {
            const int fl = free_position_[triangle_edges_(t, l)];
            if (fl >= 0) hessian.emplace_back(fj, fl, triangle_weight_[i] * b.curvature * slope[j] * slope[l]);
          }
        }
      }
    }
  }

  // Projected Newton on the free shares, within [0, 1], from a feasible shares_ (Bertsekas 1982: Newton on
  // the shares off their bounds, the held ones taken to their bound).
  void newton() {
    const Eigen::Index F = static_cast<Eigen::Index>(free_index_.size());
    double total_weight = 0.0;
    for (int e : free_index_) total_weight += weight_[e];
    double value = objective(shares_);
    Eigen::VectorXd gradient;
    std::vector<Eigen::Triplet<double>> hessian;
    for (int step = 0; step < kMaxNewtonSteps; ++step) {
      derivatives(gradient, hessian);
      // Shares at or near a bound (within the projected gradient) that the gradient pushes outward are held.
      double projected = 0.0;
      for (Eigen::Index f = 0; f < F; ++f) {
        const double k = shares_[free_index_[f]];
        projected = std::max(projected, std::abs(k - std::clamp(k - gradient[f], 0.0, 1.0)));
      }
      const double near = std::min(1e-3, projected);
      std::vector<int> moving(F, -1);
      int M = 0;
      for (Eigen::Index f = 0; f < F; ++f) {
        const double k = shares_[free_index_[f]];
        const bool held = (k <= near && gradient[f] > 0.0) || (k >= 1.0 - near && gradient[f] < 0.0);
        if (!held) moving[f] = M++;
      }
      Eigen::VectorXd reduced_step;
      if (!moving_step(gradient, hessian, moving, M, reduced_step)) return;  // shares_ stay feasible
      // Held shares go to their bound along the same path (the projected gradient step).
      Eigen::VectorXd direction(F);
      for (Eigen::Index f = 0; f < F; ++f) {
        const double k = shares_[free_index_[f]];
        direction[f] = moving[f] >= 0 ? reduced_step[moving[f]] : (gradient[f] > 0.0 ? 0.0 : 1.0) - k;
      }
      if (-gradient.dot(direction) < kTolerance * total_weight) return;
      // Backtracking along the projected path: sufficient decrease and every tangent above its floor.
      Eigen::VectorXd trial = shares_;
      double length = 1.0, trial_value = value;
      for (; length > 1e-12; length *= 0.5) {
        double decrease = 0.0;
        for (Eigen::Index f = 0; f < F; ++f) {
          const int e = free_index_[f];
          trial[e] = std::clamp(shares_[e] + length * direction[f], 0.0, 1.0);
          decrease += gradient[f] * (trial[e] - shares_[e]);
        }
        trial_value = objective(trial);
        if (trial_value <= value + 1e-4 * decrease) break;
      }
      if (length <= 1e-12) return;
      shares_.swap(trial);
      const bool stalled = value - trial_value <= kStall * value;  // rounding, not progress
      value = trial_value;
      if (stalled) return;
    }
  }

  // The Newton step (M) of the `moving` shares (their place among the M, -1 for held ones) over the
  // Hessian restricted to them; false if it is not positive definite.
  static bool moving_step(const Eigen::VectorXd& gradient, const std::vector<Eigen::Triplet<double>>& hessian,
                          const std::vector<int>& moving, int M, Eigen::VectorXd& step) {
    step = Eigen::VectorXd::Zero(M);
    if (M == 0) return true;
    std::vector<Eigen::Triplet<double>> reduced;
    reduced.reserve(hessian.size());
    for (const auto& entry : hessian) {
      if (moving[entry.row()] >= 0 && moving[entry.col()] >= 0) reduced.emplace_back(moving[entry.row()], moving[entry.col()], entry.value());
    }
    Eigen::SparseMatrix<double> matrix(M, M);
    matrix.setFromTriplets(reduced.begin(), reduced.end());
    Eigen::VectorXd rhs(M);
    for (size_t f = 0; f < moving.size(); ++f) {
      if (moving[f] >= 0) rhs[moving[f]] = -gradient[static_cast<Eigen::Index>(f)];
    }
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> factor(matrix);
    if (factor.info() != Eigen::Success) return false;
    step = factor.solve(rhs);
    return true;
  }

  // Frees the fixed edges of triangles whose barrier is on, and those of `rings` rings of triangles
  // around them (the pull spreads as they give way); true if there were any.
  bool grow(int rings) {
    std::vector<int> freed;
    for (Eigen::Index t : triangles_) {
      const Eigen::Vector3d x = tangents_at(shares_, t);
      bool on = false;
      for (int corner = 0; corner < 3; ++corner) on = on || ratio(t, corner, x) < 1.0;
      if (!on) continue;
      for (int j = 0; j < 3; ++j) free_edge(triangle_edges_(t, j), freed);
    }
    size_t ring_start = 0;
    for (int ring = 0; ring < rings; ++ring) {
      const size_t ring_end = freed.size();
      for (size_t i = ring_start; i < ring_end; ++i) {
        const int e = freed[i];
        for (int k = start_[e]; k < start_[e + 1]; ++k) {
          for (int j = 0; j < 3; ++j) free_edge(triangle_edges_(list_[k], j), freed);
        }
      }
      ring_start = ring_end;
    }
    return !freed.empty();
  }
  void free_edge(int e, std::vector<int>& freed) {
    if (free_[e] || change_[e] == 0.0) return;
    free_[e] = true;
    freed.push_back(e);
  }

  const TriangleEdges& triangle_edges_;
  const std::vector<int>& start_;
  const std::vector<int>& list_;
  const Eigen::VectorXd& convex_;
  const Eigen::VectorXd& change_;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> floor_, width_;  // per triangle corner
  Eigen::VectorXd weight_;                                                    // q_e
  Eigen::VectorXd shares_;
  std::vector<bool> free_;
  std::vector<int> free_index_, free_position_;
  std::vector<Eigen::Index> triangles_;
  std::vector<double> triangle_weight_;
};

}  // namespace

FeatureBlend::FeatureBlend(const MeshTopology& topology, const RowMatrix& features)
    : triangle_edges_(topology.triangle_edges()), features_(features) {
  const Eigen::Index E = features.cols() / 2;
  edge_triangle_start_.assign(E + 1, 0);
  for (Eigen::Index t = 0; t < triangle_edges_.rows(); ++t) {
    for (int j = 0; j < 3; ++j) ++edge_triangle_start_[triangle_edges_(t, j) + 1];
  }
  for (Eigen::Index e = 0; e < E; ++e) edge_triangle_start_[e + 1] += edge_triangle_start_[e];
  edge_triangle_list_.resize(edge_triangle_start_[E]);
  std::vector<int> next(edge_triangle_start_.begin(), edge_triangle_start_.end() - 1);
  for (Eigen::Index t = 0; t < triangle_edges_.rows(); ++t) {
    for (int j = 0; j < 3; ++j) edge_triangle_list_[next[triangle_edges_(t, j)]++] = static_cast<int>(t);
  }
}

Eigen::VectorXd FeatureBlend::blend(const Eigen::Ref<const Eigen::VectorXd>& weights) const {
  return blend_towards(weights, features_.transpose() * weights);
}

Eigen::VectorXd FeatureBlend::blend_towards(const Eigen::Ref<const Eigen::VectorXd>& weights, Eigen::VectorXd linear) const {
  if (weights.minCoeff() >= 0.0) return linear;
  const Eigen::VectorXd positive = weights.cwiseMax(0.0);
  const Eigen::VectorXd convex = features_.transpose() * (positive / positive.sum());
  const Eigen::Index E = features_.cols() / 2;
  const Eigen::VectorXd convex_lengths = convex.tail(E), change = linear.tail(E) - convex_lengths;
  const Eigen::VectorXd kept =
      SharePull(triangle_edges_, edge_triangle_start_, edge_triangle_list_, convex_lengths, change,
                Eigen::VectorXd(linear.head(E) - convex.head(E))).solve();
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
