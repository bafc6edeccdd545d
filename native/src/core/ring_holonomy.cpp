#include "core/ring_holonomy.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>

namespace shape_manifold::detail {
namespace {

// One corner of a triangle seen from its vertex v: the triangle is (v, from, to) in its orientation.
struct Corner {
  int from, to;
  int spoke, rim;  // edges (v, from) and (from, to)
};

std::vector<std::vector<Corner>> corners_by_vertex(const MeshTopology& topology) {
  std::vector<std::vector<Corner>> corners(topology.vertex_count());
  const auto& triangles = topology.triangles();
  const auto& sides = topology.triangle_edges();  // side k joins corners k and k + 1
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int j = 0; j < 3; ++j) {
      const int k = (j + 1) % 3, l = (j + 2) % 3;
      corners[triangles(t, j)].push_back({triangles(t, k), triangles(t, l), sides(t, j), sides(t, k)});
    }
  }
  return corners;
}

// The ring of v as spokes and rims in walking order, or nothing when its corners do not form one
// closed fan over interior edges.
bool walk_ring(const std::vector<Corner>& corners, const MeshTopology& topology, std::vector<int>& spokes,
               std::vector<int>& rims) {
  spokes.clear();
  rims.clear();
  if (corners.size() < 3) return false;
  std::size_t at = 0;
  for (std::size_t step = 0; step < corners.size(); ++step) {
    const Corner& corner = corners[at];
    if (topology.edge_kinds()[corner.spoke] != EdgeKind::Interior) return false;
    spokes.push_back(corner.spoke);
    rims.push_back(corner.rim);
    const auto next = std::find_if(corners.begin(), corners.end(), [&](const Corner& c) { return c.from == corner.to; });
    if (next == corners.end()) return false;
    at = static_cast<std::size_t>(next - corners.begin());
    if (at == 0) return step + 1 == corners.size();
  }
  return false;
}

// The corner angle opposite side c of a triangle with sides a, b next to it (law of cosines).
double corner_angle(double a, double b, double c) {
  if (a <= 0.0 || b <= 0.0) return 0.0;
  return std::acos(std::clamp((a * a + b * b - c * c) / (2.0 * a * b), -1.0, 1.0));
}

// A turn by `angle` (any real number, not taken modulo 2 pi) about a coordinate axis, as a unit quaternion.
Eigen::Quaterniond axis_turn(double angle, int axis) {
  Eigen::Quaterniond q(std::cos(0.5 * angle), 0.0, 0.0, 0.0);
  q.vec()[axis] = std::sin(0.5 * angle);
  return q;
}

constexpr double kTwoPi = 2.0 * M_PI;

// Which poses walk each ring to +1, and how far each ring is from all poses agreeing.
struct RingWalkSigns {
  VertexRings rings;
  std::vector<int> ring_of;                 // #V: the vertex's ring, or -1
  std::vector<std::vector<char>> positive;  // #rings x n
  std::vector<int> plus;                    // #rings: poses walking it to +1
  std::vector<char> closed_in_every_pose;   // #rings

  // Poses walking ring k the other way than most, were `plus_count` poses to walk it to +1 (0 for a ring
  // not closed in every pose).
  int minority(int k, int plus_count) const {
    const int n = static_cast<int>(positive[k].size());
    return closed_in_every_pose[k] ? std::min(plus_count, n - plus_count) : 0;
  }
};

RingWalkSigns ring_walk_signs(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& features) {
  RingWalkSigns signs{vertex_rings(topology), std::vector<int>(topology.vertex_count(), -1), {}, {}, {}};
  const int R = signs.rings.count();
  const Eigen::Index n = features.rows();
  signs.positive.assign(R, std::vector<char>(n, 0));
  signs.plus.assign(R, 0);
  signs.closed_in_every_pose.assign(R, 1);
  for (int k = 0; k < R; ++k) signs.ring_of[signs.rings.vertex[k]] = k;
  for (Eigen::Index p = 0; p < n; ++p) {
    const Eigen::VectorXd w = ring_walk_w(signs.rings, features.row(p).transpose());
    for (int k = 0; k < R; ++k) {
      if (std::abs(w[k]) < kClosedRingWalk) signs.closed_in_every_pose[k] = 0;
      signs.positive[k][p] = w[k] > 0.0;
      signs.plus[k] += w[k] > 0.0;
    }
  }
  return signs;
}

// Takes interior edge e's column to its principal values (in [-pi, pi]: the arc that does not pass +-pi) when
// that leaves every ring at its ends that closes in every pose walked alike by all poses, and one of them was not
// before; returns whether it did. A value changes by 2 pi on some poses, and each such pose walks both
// rings the other way.
bool take_fold_free_arc(int e, const MeshTopology& topology, Eigen::Ref<RowMatrix> features, RingWalkSigns& signs) {
  if (features.col(e).cwiseAbs().maxCoeff() <= M_PI) return false;
  const std::array<int, 2> ends{signs.ring_of[topology.edges()(e, 0)], signs.ring_of[topology.edges()(e, 1)]};
  std::vector<Eigen::Index> turned;
  Eigen::VectorXd principal(features.rows());
  for (Eigen::Index p = 0; p < features.rows(); ++p) {
    principal[p] = std::remainder(features(p, e), kTwoPi);
    if (std::lround((principal[p] - features(p, e)) / kTwoPi) % 2 != 0) turned.push_back(p);
  }
  bool mends = false;
  for (int k : ends) {
    if (k < 0 || !signs.closed_in_every_pose[k]) continue;
    int plus = signs.plus[k];
    for (Eigen::Index p : turned) plus += signs.positive[k][p] ? -1 : 1;
    if (signs.minority(k, plus) != 0) return false;
    mends |= signs.minority(k, signs.plus[k]) != 0;
  }
  if (!mends) return false;
  for (Eigen::Index p : turned) {
    for (int k : ends) {
      if (k < 0) continue;
      signs.plus[k] += signs.positive[k][p] ? -1 : 1;
      signs.positive[k][p] ^= 1;
    }
  }
  features.col(e) = principal;
  return true;
}

}  // namespace

VertexRings vertex_rings(const MeshTopology& topology) {
  VertexRings rings;
  rings.offsets.push_back(0);
  const std::vector<std::vector<Corner>> corners = corners_by_vertex(topology);
  std::vector<int> spokes, rims;
  for (int v = 0; v < topology.vertex_count(); ++v) {
    if (!walk_ring(corners[v], topology, spokes, rims)) continue;
    rings.vertex.push_back(v);
    rings.spoke.insert(rings.spoke.end(), spokes.begin(), spokes.end());
    rings.rim.insert(rings.rim.end(), rims.begin(), rims.end());
    rings.offsets.push_back(static_cast<int>(rings.spoke.size()));
  }
  return rings;
}

Eigen::VectorXd ring_walk_w(const VertexRings& rings, const Eigen::Ref<const Eigen::VectorXd>& features) {
  const Eigen::Index E = features.size() / 2;
  Eigen::VectorXd w(rings.count());
  for (int k = 0; k < rings.count(); ++k) {
    const int begin = rings.offsets[k], end = rings.offsets[k + 1];
    Eigen::Quaterniond walk = Eigen::Quaterniond::Identity();
    for (int i = begin; i < end; ++i) {
      const int next = i + 1 < end ? i + 1 : begin;
      const double corner = corner_angle(features[E + rings.spoke[i]], features[E + rings.spoke[next]], features[E + rings.rim[i]]);
      walk = walk * axis_turn(corner, 2) * axis_turn(features[rings.spoke[next]], 0);
    }
    w[k] = walk.w();
  }
  return w;
}

int take_fold_free_arcs_where_rings_agree(const MeshTopology& topology, Eigen::Ref<RowMatrix> features) {
  if (features.rows() < 2) return 0;
  RingWalkSigns signs = ring_walk_signs(topology, features);
  int taken = 0;
  for (int e : topology.interior_edges()) taken += take_fold_free_arc(e, topology, features, signs);
  return taken;
}

}  // namespace shape_manifold::detail
