#include "solvers/frame_solver.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shape_manifold::detail {
namespace {

int side_of(const Triangles& triangle_edges, int t, int e) {
  for (int k = 0; k < 3; ++k) {
    if (triangle_edges(t, k) == e) return k;
  }
  return -1;
}

// Interior-edge adjacency of the triangles (CSR): neighbours of t are the edge slots
// [offsets[t], offsets[t + 1]), each an index into the interior edge list.
struct DualGraph {
  std::vector<int> offsets, slots;
};

DualGraph dual_graph(int triangle_count, const std::vector<int>& first, const std::vector<int>& second) {
  DualGraph graph;
  graph.offsets.assign(triangle_count + 1, 0);
  for (std::size_t i = 0; i < first.size(); ++i) {
    ++graph.offsets[first[i] + 1];
    ++graph.offsets[second[i] + 1];
  }
  for (int t = 0; t < triangle_count; ++t) graph.offsets[t + 1] += graph.offsets[t];
  graph.slots.resize(graph.offsets.back());
  std::vector<int> fill(graph.offsets.begin(), graph.offsets.end() - 1);
  for (std::size_t i = 0; i < first.size(); ++i) {
    graph.slots[fill[first[i]]++] = static_cast<int>(i);
    graph.slots[fill[second[i]]++] = static_cast<int>(i);
  }
  return graph;
}

// Breadth-first search from `source`; fills order and the edge slot that reached each triangle.
void breadth_first(const DualGraph& graph, const std::vector<int>& first, const std::vector<int>& second,
                   int source, std::vector<int>& order, std::vector<int>& reached_by, std::vector<int>& stamp,
                   int mark) {
  order.clear();
  order.push_back(source);
  stamp[source] = mark;
  reached_by[source] = -1;
  for (std::size_t head = 0; head < order.size(); ++head) {
    const int t = order[head];
    for (int s = graph.offsets[t]; s < graph.offsets[t + 1]; ++s) {
      const int i = graph.slots[s];
      const int u = first[i] == t ? second[i] : first[i];
      if (stamp[u] == mark) continue;
      stamp[u] = mark;
      reached_by[u] = i;
      order.push_back(u);
    }
  }
}

Eigen::Matrix3d rotation_z(double c, double s) {
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

}  // namespace

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  const double scale = m.norm();
  if (scale > 0.0) {
    Eigen::Matrix3d x = m / scale;
    if (x.determinant() > 1e-6) {
      for (int i = 0; i < 30; ++i) {  // Newton's polar iteration, quadratic near a rotation
        const Eigen::Matrix3d next = 0.5 * (x + x.inverse().transpose());
        const double change = (next - x).squaredNorm();
        x = next;
        if (change < 1e-28) return x;
      }
      return x;
    }
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d signs(1.0, 1.0, (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0);
  return svd.matrixU() * signs.asDiagonal() * svd.matrixV().transpose();
}

namespace {

// Singular value ratio s_3 / s_1 below which a solved block counts as collapsing (soft_rotation).
constexpr double kCollapsed = 0.4;

// The rotation part of m where m is clearly one, fading to m itself along directions in which m
// collapses: A diag(h(s_i / s_1)) B^T from the SVD m = A diag(s) B^T, the sign of the last column
// chosen as for the nearest rotation, h(r) = min(1, r / r0). Continuous in m (the sign flip happens
// where s_3 = 0, where h is 0), and the nearest rotation wherever s_3 >= r0 s_1.
Eigen::Matrix3d soft_rotation(const Eigen::Matrix3d& m, double r0) {
  // s_3 >= 2 det / |m|^2 and s_1 <= |m|: a cheap test that s_3 >= r0 s_1, true near every rotation.
  const double norm = m.norm(), det = m.determinant();
  if (norm > 0.0 && 2.0 * det >= r0 * norm * norm * norm) return nearest_rotation(m);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s[0] > 0.0)) return Eigen::Matrix3d::Zero();
  if (s[2] >= r0 * s[0]) return nearest_rotation(m);
  const double sign = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Vector3d h(std::min(1.0, s[0] / (r0 * s[0])), std::min(1.0, s[1] / (r0 * s[0])), sign * std::min(1.0, s[2] / (r0 * s[0])));
  return svd.matrixU() * h.asDiagonal() * svd.matrixV().transpose();
}

}  // namespace

FrameSolver::FrameSolver(const MeshTopology& topology) {
  const int T = topology.triangle_count();
  edges_ = topology.interior_edges();
  for (int e : edges_) {
    first_.push_back(topology.edge_triangles()(e, 0));
    second_.push_back(topology.edge_triangles()(e, 1));
    first_side_.push_back(side_of(topology.triangle_edges(), first_.back(), e));
    second_side_.push_back(side_of(topology.triangle_edges(), second_.back(), e));
  }
  const DualGraph graph = dual_graph(T, first_, second_);

  component_.assign(T, -1);
  reduced_.assign(T, -1);
  std::vector<int> stamp(T, -1), order, reached_by(T, -1);
  int mark = 0;
  for (int seed = 0; seed < T; ++seed) {
    if (component_[seed] >= 0) continue;
    // A centre of the component: the middle of a pseudo-diameter path found by two searches. It keeps
    // every triangle close to the anchor, so that inconsistent (blended) data spreads its error evenly.
    breadth_first(graph, first_, second_, seed, order, reached_by, stamp, mark++);
    const int far = order.back();
    breadth_first(graph, first_, second_, far, order, reached_by, stamp, mark++);
    std::vector<int> path{order.back()};
    while (reached_by[path.back()] >= 0) {
      const int i = reached_by[path.back()];
      path.push_back(first_[i] == path.back() ? second_[i] : first_[i]);
    }
    const int anchor = path[path.size() / 2];
    breadth_first(graph, first_, second_, anchor, order, reached_by, stamp, mark++);
    const int component = static_cast<int>(anchors_.size());
    anchors_.push_back(anchor);
    for (int t : order) component_[t] = component;
  }
  for (int t = 0; t < T; ++t) {
    if (t != anchors_[component_[t]]) reduced_[t] = unknowns_++;
  }
  build_connection_pattern();
  build_vertex_rings(topology);
}

void FrameSolver::build_connection_pattern() {
  std::vector<std::vector<int>> neighbours(unknowns_);
  for (std::size_t i = 0; i < first_.size(); ++i) {
    const int a = reduced_[first_[i]], b = reduced_[second_[i]];
    if (a < 0 || b < 0) continue;
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
  connection_ = std::make_shared<const BlockPattern>(neighbours);
  edge_slot_.assign(first_.size(), {-1, 0});
  for (std::size_t i = 0; i < first_.size(); ++i) {
    const int a = reduced_[first_[i]], b = reduced_[second_[i]];
    if (a >= 0 && b >= 0) edge_slot_[i] = connection_->off_diagonal_slot(b, a);
  }
}

void FrameSolver::build_vertex_rings(const MeshTopology& topology) {
  const auto& triangles = topology.triangles();
  const auto& triangle_edges = topology.triangle_edges();
  std::vector<int> slot_of_edge(topology.edge_count(), -1);
  for (std::size_t i = 0; i < edges_.size(); ++i) slot_of_edge[edges_[i]] = static_cast<int>(i);
  std::vector<int> first_triangle(topology.vertex_count(), -1);
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      if (first_triangle[triangles(t, k)] < 0) first_triangle[triangles(t, k)] = t;
    }
  }
  edge_rings_.assign(edges_.size(), {-1, -1});
  ring_offsets_.assign(1, 0);
  std::vector<int> steps;
  for (int v = 0; v < topology.vertex_count(); ++v) {
    const int start = first_triangle[v];
    if (start < 0) continue;
    // Walk across the edges at v from triangle to triangle until the fan closes (or meets an edge
    // without a transition: then v has no closed ring and no holonomy to measure).
    steps.clear();
    int t = start, entered = -1;
    bool closed = false;
    for (int guard = 0; guard <= topology.triangle_count(); ++guard) {
      int k = 0;
      while (triangles(t, k) != v) ++k;
      const int exit = triangle_edges(t, k) != entered ? triangle_edges(t, k) : triangle_edges(t, (k + 2) % 3);
      const int i = slot_of_edge[exit];
      if (i < 0) break;
      const bool forwards = first_[i] == t;
      steps.push_back(2 * i + (forwards ? 0 : 1));
      t = forwards ? second_[i] : first_[i];
      entered = exit;
      if (t == start) {
        closed = true;
        break;
      }
    }
    if (!closed) continue;
    const int ring = static_cast<int>(ring_vertex_.size());
    ring_vertex_.push_back(v);
    for (int step : steps) {
      auto& ends = edge_rings_[step / 2];
      (ends[0] < 0 ? ends[0] : ends[1]) = ring;
    }
    ring_steps_.insert(ring_steps_.end(), steps.begin(), steps.end());
    ring_offsets_.push_back(static_cast<int>(ring_steps_.size()));
  }
  std::vector<int> ring_of_vertex(topology.vertex_count(), -1);
  for (std::size_t r = 0; r < ring_vertex_.size(); ++r) ring_of_vertex[ring_vertex_[r]] = static_cast<int>(r);
  triangle_rings_.resize(topology.triangle_count());
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) triangle_rings_[t][k] = ring_of_vertex[triangles(t, k)];
  }
}

void FrameSolver::transitions(const LocalTriangles& local, const Eigen::Ref<const Eigen::VectorXd>& angles,
                              std::vector<Eigen::Matrix3d>& out) const {
  out.resize(edges_.size());
  for (std::size_t i = 0; i < edges_.size(); ++i) {
    // Edge direction v0 -> v1 in each triangle's plane: forwards in the first, backwards in the second.
    const int k1 = first_side_[i], k2 = second_side_[i];
    const auto& c1 = local.corners.row(first_[i]);
    const auto& c2 = local.corners.row(second_[i]);
    const Eigen::Vector2d u1(c1[2 * ((k1 + 1) % 3)] - c1[2 * k1], c1[2 * ((k1 + 1) % 3) + 1] - c1[2 * k1 + 1]);
    const Eigen::Vector2d u2(c2[2 * k2] - c2[2 * ((k2 + 1) % 3)], c2[2 * k2 + 1] - c2[2 * ((k2 + 1) % 3) + 1]);
    const double n1 = u1.norm(), n2 = u2.norm();
    const double theta = angles[edges_[i]];
    Eigen::Matrix3d fold;  // rotation by theta about the edge (local x axis of the edge frame)
    fold << 1, 0, 0, 0, std::cos(theta), -std::sin(theta), 0, std::sin(theta), std::cos(theta);
    // R_second = R_first * Rz(alpha1) Rx(theta) Rz(-alpha2): the shared edge keeps its direction and the
    // second normal is the first turned by theta about it (paper section 3's signed dihedral angle).
    out[i] = rotation_z(u1.x() / n1, u1.y() / n1) * fold * rotation_z(u2.x() / n2, -u2.y() / n2);
  }
}

Eigen::VectorXd FrameSolver::ring_holonomy(const std::vector<Eigen::Matrix3d>& transition) const {
  // Holonomy of each closed ring: the rotation picked up by carrying a frame once around the vertex;
  // the identity for features that a mesh realises.
  Eigen::VectorXd holonomy(ring_vertex_.size());
  for (std::size_t r = 0; r < ring_vertex_.size(); ++r) {
    Eigen::Matrix3d carried = Eigen::Matrix3d::Identity();
    for (int s = ring_offsets_[r]; s < ring_offsets_[r + 1]; ++s) {
      const int step = ring_steps_[s];
      carried = step % 2 == 0 ? Eigen::Matrix3d(carried * transition[step / 2])
                              : Eigen::Matrix3d(carried * transition[step / 2].transpose());
    }
    holonomy[r] = std::acos(std::clamp(0.5 * (carried.trace() - 1.0), -1.0, 1.0));
  }
  return holonomy;
}

Eigen::VectorXd FrameSolver::consistency_weights(const Eigen::VectorXd& holonomy) const {
  constexpr double kTolerated = 0.1;  // radians of holonomy at which an edge's weight halves
  Eigen::VectorXd weights(edges_.size());
  for (std::size_t i = 0; i < edges_.size(); ++i) {
    double worst = 0.0;
    for (int ring : edge_rings_[i]) {
      if (ring >= 0) worst = std::max(worst, holonomy[ring]);
    }
    weights[i] = 1.0 / (1.0 + (worst / kTolerated) * (worst / kTolerated));
  }
  return weights;
}

Eigen::VectorXd FrameSolver::prior_weights(const Eigen::VectorXd& holonomy, const Eigen::VectorXd& trust) const {
  // Rises from kBase towards kPinned with the worst holonomy at the triangle's corners: where a
  // vertex's transitions do not close up, its triangles follow the reference rather than edges that
  // contradict each other. It rises at a holonomy far below the one at which the edges' weights fall,
  // so that the reference takes over while the blend is still near a pose, where reference and edges
  // agree; taking over later, where they already disagree, moves those triangles in a jump.
  constexpr double kTolerated = 0.0125;  // radians of holonomy at which the weight is halfway up
  constexpr double kBase = 1e-6;      // everywhere: sets the turn of parts that no trusted edge holds
  constexpr double kPinned = 1.0;     // as strong as one consistent edge
  Eigen::VectorXd weights(triangle_rings_.size());
  for (std::size_t t = 0; t < triangle_rings_.size(); ++t) {
    double worst = 0.0;
    for (int ring : triangle_rings_[t]) {
      if (ring >= 0) worst = std::max(worst, holonomy[ring]);
    }
    const double q = (worst / kTolerated) * (worst / kTolerated);
    weights[t] = trust[t] * (kBase + kPinned * q / (1.0 + q));
  }
  return weights;
}

BlockCholesky::Rhs FrameSolver::assemble(const std::vector<Eigen::Matrix3d>& transition, const Eigen::VectorXd& weights,
                                         const Frames& reference, const Eigen::VectorXd& prior, BlockCholesky& matrix,
                                         BlockCholesky::Rhs& pinned) const {
  // Unknowns Y_f = R_f^T; each edge asks Y_b = T^T Y_a, each triangle Y_f = (Q P_f)^T. Normal
  // equations: diagonal blocks sum w I + lambda I, the block (b, a) is -w T^T; anchors (Y = I) move to
  // the right-hand side, and the prior's right-hand side lambda P_f^T is returned apart (`pinned`),
  // to be turned by Q^T after the solve.
  matrix.clear();
  std::vector<Eigen::Matrix3d>& blocks = matrix.values();
  BlockCholesky::Rhs rhs = BlockCholesky::Rhs::Zero(3 * unknowns_, 3);
  pinned = BlockCholesky::Rhs::Zero(3 * unknowns_, 3);
  for (std::size_t i = 0; i < first_.size(); ++i) {
    const int a = reduced_[first_[i]], b = reduced_[second_[i]];
    const double w = weights[i];
    for (int u : {a, b}) {
      if (u >= 0) blocks[matrix.pattern().diagonal_slot[u]].diagonal().array() += w;
    }
    if (a >= 0 && b >= 0) {
      const auto [slot, transposed] = edge_slot_[i];
      blocks[slot] -= transposed ? Eigen::Matrix3d(w * transition[i]) : Eigen::Matrix3d(w * transition[i].transpose());
    } else if (b >= 0) {
      rhs.middleRows<3>(3 * b) += w * transition[i].transpose();
    } else if (a >= 0) {
      rhs.middleRows<3>(3 * a) += w * transition[i];
    }
  }
  for (std::size_t t = 0; t < reference.size(); ++t) {
    const int u = reduced_[t];
    if (u < 0) continue;
    blocks[matrix.pattern().diagonal_slot[u]].diagonal().array() += prior[t];
    pinned.middleRows<3>(3 * u) = prior[t] * reference[t].transpose();
  }
  return rhs;
}

void FrameSolver::solve(const LocalTriangles& local, const Eigen::Ref<const Eigen::VectorXd>& angles, const Frames& reference,
                        const Eigen::VectorXd& trust, Frames& frames, FrameWorkspace& workspace, int threads) const {
  frames.assign(reduced_.size(), Eigen::Matrix3d::Identity());
  if (unknowns_ == 0) return;
  const System system = build_system(local, angles, reference, trust, workspace);
  const std::vector<Eigen::Matrix3d>& transition = system.transition;
  const Eigen::VectorXd &prior = system.prior, &weights = system.weights;
  const BlockCholesky::Rhs &rhs = system.rhs, &pinned = system.pinned;
  if (!workspace.connection->factorize(threads)) throw std::runtime_error("frame solve: connection Laplacian is not positive definite");
  const BlockCholesky::Rhs y0 = workspace.connection->solve(rhs);
  BlockCholesky::Rhs y = y0;
  if (prior.maxCoeff() > 0.0) {
    // The reference lives in its own space, the anchors' frames in theirs: Y = Y0 + Z Q^T for the turn
    // Q between them. Over rotations Q the relaxed energy is const + 2 tr(K Q^T) (the terms quadratic
    // in Q do not depend on it, as Q^T Q = I), least at Q = nearest_rotation(-K); K sums u^T v over the
    // residuals u + v Q^T of every equation.
    const BlockCholesky::Rhs z = workspace.connection->solve(pinned);
    auto y0_of = [&](int t) -> Eigen::Matrix3d { return reduced_[t] < 0 ? Eigen::Matrix3d::Identity() : Eigen::Matrix3d(y0.middleRows<3>(3 * reduced_[t])); };
    auto z_of = [&](int t) -> Eigen::Matrix3d { return reduced_[t] < 0 ? Eigen::Matrix3d::Zero() : Eigen::Matrix3d(z.middleRows<3>(3 * reduced_[t])); };
    std::vector<Eigen::Matrix3d> k(anchors_.size(), Eigen::Matrix3d::Zero());  // one turn per dual component
    for (std::size_t i = 0; i < first_.size(); ++i) {
      const Eigen::Matrix3d tt = transition[i].transpose();
      const Eigen::Matrix3d u = y0_of(second_[i]) - tt * y0_of(first_[i]);
      const Eigen::Matrix3d v = z_of(second_[i]) - tt * z_of(first_[i]);
      k[component_[first_[i]]] += weights[i] * u.transpose() * v;
    }
    for (std::size_t t = 0; t < frames.size(); ++t) {
      if (prior[t] == 0.0 || reduced_[t] < 0) continue;
      k[component_[t]] += prior[t] * y0_of(t).transpose() * (z_of(t) - reference[t].transpose());
    }
    std::vector<Eigen::Matrix3d> turns(k.size());
    for (std::size_t c = 0; c < k.size(); ++c) turns[c] = nearest_rotation(-k[c]);
    for (std::size_t t = 0; t < frames.size(); ++t) {
      if (reduced_[t] >= 0) y.middleRows<3>(3 * reduced_[t]) += z.middleRows<3>(3 * reduced_[t]) * turns[component_[t]].transpose();
    }
  }
  for (std::size_t t = 0; t < frames.size(); ++t) {
    if (reduced_[t] >= 0) frames[t] = soft_rotation(y.middleRows<3>(3 * reduced_[t]).transpose(), kCollapsed);
  }
}

FrameSolver::System FrameSolver::build_system(const LocalTriangles& local, const Eigen::Ref<const Eigen::VectorXd>& angles,
                                              const Frames& reference, const Eigen::VectorXd& trust,
                                              FrameWorkspace& workspace) const {
  System system;
  transitions(local, angles, system.transition);
  if (!workspace.connection) workspace.connection = std::make_unique<BlockCholesky>(connection_);
  const Eigen::VectorXd holonomy = ring_holonomy(system.transition);
  system.prior = prior_weights(holonomy, trust);
  system.weights = consistency_weights(holonomy);
  system.rhs = assemble(system.transition, system.weights, reference, system.prior, *workspace.connection, system.pinned);
  return system;
}

BlockCholesky::Rhs FrameSolver::connection_system(const LocalTriangles& local, const Eigen::Ref<const Eigen::VectorXd>& angles,
                                                  const Frames& reference, const Eigen::VectorXd& trust,
                                                  FrameWorkspace& workspace) const {
  return build_system(local, angles, reference, trust, workspace).rhs;
}

}  // namespace shape_manifold::detail
