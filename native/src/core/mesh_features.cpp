#include "shape_manifold/mesh_features.h"

#include "core/ring_holonomy.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace shape_manifold {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

Eigen::Vector3d row(const Eigen::Ref<const Points>& positions, int v) { return positions.row(v).transpose(); }

// A power of two that brings `largest` (> 0) to [1, 2): multiplying by it is exact, so products of
// values scaled by it neither overflow nor underflow and elsewhere give the same bits as unscaled.
// Clamped so that the factor itself stays finite for subnormal values.
double unit_scale(double largest) { return std::ldexp(1.0, std::min(-std::ilogb(largest), 1000)); }

// |d|, without the underflow of squaring tiny coordinates.
double edge_length(const Eigen::Vector3d& d) {
  const double largest = d.cwiseAbs().maxCoeff();
  if (largest == 0.0) return 0.0;
  const double scale = unit_scale(largest);
  return (d * scale).norm() / scale;
}

// Two sides of triangle t from its first corner.
Eigen::Matrix<double, 3, 2> triangle_sides(const Eigen::Ref<const Points>& positions, const Triangles& triangles, int t) {
  const Eigen::Vector3d a = row(positions, triangles(t, 0));
  Eigen::Matrix<double, 3, 2> sides;
  sides << row(positions, triangles(t, 1)) - a, row(positions, triangles(t, 2)) - a;
  return sides;
}

// The signed angle of interior edge `edge` (see dihedral_angle()); positions are checked by the caller.
// The sides are scaled by unit_scale() of the largest coordinate difference.
double interior_dihedral(const MeshTopology& topology, const Eigen::Ref<const Points>& positions, int edge) {
  const auto& edges = topology.edges();
  Eigen::Matrix<double, 3, 2> sides1 = triangle_sides(positions, topology.triangles(), topology.edge_triangles()(edge, 0));
  Eigen::Matrix<double, 3, 2> sides2 = triangle_sides(positions, topology.triangles(), topology.edge_triangles()(edge, 1));
  Eigen::Vector3d direction = row(positions, edges(edge, 1)) - row(positions, edges(edge, 0));
  const double largest = std::max({sides1.cwiseAbs().maxCoeff(), sides2.cwiseAbs().maxCoeff(), direction.cwiseAbs().maxCoeff()});
  if (largest == 0.0) return 0.0;
  const double scale = unit_scale(largest);
  sides1 *= scale;
  sides2 *= scale;
  direction *= scale;
  const Eigen::Vector3d n1 = sides1.col(0).cross(sides1.col(1)), n2 = sides2.col(0).cross(sides2.col(1));
  const double length = direction.norm();
  if (length == 0.0) return 0.0;
  // theta = atan2(e . (n1 x n2), n1 . n2) (paper section 3); unnormalised normals scale both alike.
  return std::atan2(direction.dot(n1.cross(n2)) / length, n1.dot(n2));
}

void check_positions(const MeshTopology& topology, const Eigen::Ref<const Points>& positions) {
  if (positions.rows() != topology.vertex_count()) {
    throw std::invalid_argument("positions have " + std::to_string(positions.rows()) +
                                " rows but the mesh has " + std::to_string(topology.vertex_count()) +
                                " vertices");
  }
  require_computable(positions, "positions");
}

}  // namespace

namespace {

[[noreturn]] void throw_not_finite(const char* what, Eigen::Index row) {
  throw std::invalid_argument(std::string(what) + " row " + std::to_string(row) + " holds a NaN or infinite value");
}

// Throws if row `row` of `values` (finite) holds a magnitude above kLargestCoordinate.
void require_not_too_large(const Eigen::Ref<const RowMatrix>& values, Eigen::Index row, const char* what) {
  Eigen::Index column = 0;
  const double largest = values.row(row).size() == 0 ? 0.0 : values.row(row).cwiseAbs().maxCoeff(&column);
  if (largest > kLargestCoordinate) {
    std::ostringstream message;
    message << what << " row " << row << " holds " << values(row, column)
            << ", too large to compute with (magnitude above " << kLargestCoordinate << ")";
    throw std::invalid_argument(message.str());
  }
}

}  // namespace

void require_finite(const Eigen::Ref<const RowMatrix>& values, const char* what) {
  if (!values.allFinite()) {
    for (Eigen::Index i = 0; i < values.rows(); ++i) {
      if (!values.row(i).allFinite()) throw_not_finite(what, i);
    }
  }
}

void require_computable(const Eigen::Ref<const RowMatrix>& values, const char* what) {
  require_finite(values, what);
  for (Eigen::Index i = 0; i < values.rows(); ++i) require_not_too_large(values, i, what);
}

void require_computable_row(const Eigen::Ref<const RowMatrix>& values, Eigen::Index row, const char* what) {
  assert(row >= 0 && row < values.rows());
  if (!values.row(row).allFinite()) throw_not_finite(what, row);
  require_not_too_large(values, row, what);
}

double dihedral_angle(const MeshTopology& topology, const Eigen::Ref<const Points>& positions, int edge) {
  if (edge < 0 || edge >= topology.edge_count()) {
    throw std::invalid_argument("edge " + std::to_string(edge) + " is outside [0, " + std::to_string(topology.edge_count()) + ")");
  }
  check_positions(topology, positions);
  return topology.edge_kinds()[edge] == EdgeKind::Interior ? interior_dihedral(topology, positions, edge) : 0.0;
}

double mean_edge_length(const MeshTopology& topology, const Eigen::Ref<const Points>& positions) {
  if (topology.edge_count() == 0) return 0.0;
  double total = 0.0;
  for (int e = 0; e < topology.edge_count(); ++e) {
    total += (positions.row(topology.edges()(e, 0)) - positions.row(topology.edges()(e, 1))).norm();
  }
  return total / topology.edge_count();
}

Eigen::VectorXd mesh_features(const MeshTopology& topology, const Eigen::Ref<const Points>& positions) {
  check_positions(topology, positions);
  const int E = topology.edge_count();
  Eigen::VectorXd features = Eigen::VectorXd::Zero(2 * E);
  const auto& edges = topology.edges();
  for (int e = 0; e < E; ++e) {
    if (topology.edge_kinds()[e] == EdgeKind::Interior) features[e] = interior_dihedral(topology, positions, e);
    features[E + e] = edge_length(row(positions, edges(e, 1)) - row(positions, edges(e, 0)));
  }
  return features;
}

namespace {

// The arcs that hold a column's values, one per gap between circular neighbours: cutting the circle at
// a gap leaves an arc of length 2 pi - gap starting at the value after the gap.
struct Arc {
  double start;   // in (-pi, pi]
  double length;  // in [0, 2 pi)
};

// std::remainder(angle, 2 pi), the representative in [-pi, pi], without its division where the angle lies
// there already, as every dihedral angle of a pose does: for |angle| <= pi the remainder is the angle itself.
double principal_angle(double angle) { return std::abs(angle) <= M_PI ? angle : std::remainder(angle, kTwoPi); }

std::vector<Arc> arcs_holding(const Eigen::Ref<const Eigen::VectorXd>& column) {
  std::vector<double> sorted(column.size());
  for (Eigen::Index i = 0; i < column.size(); ++i) sorted[i] = principal_angle(column[i]);
  std::sort(sorted.begin(), sorted.end());
  std::vector<Arc> arcs;
  const std::size_t n = sorted.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double after = i + 1 < n ? sorted[i + 1] : sorted[0] + kTwoPi;
    arcs.push_back({i + 1 < n ? sorted[i + 1] : sorted[0], kTwoPi - (after - sorted[i])});
  }
  return arcs;
}

// The column's values put on `arc`, shifted by 2 pi k so that the arc's middle lies in (-pi, pi].
Eigen::VectorXd values_on(const Eigen::Ref<const Eigen::VectorXd>& column, const Arc& arc) {
  const double shift = -kTwoPi * std::round((arc.start + 0.5 * arc.length) / kTwoPi);
  Eigen::VectorXd values(column.size());
  for (Eigen::Index i = 0; i < column.size(); ++i) {
    double value = principal_angle(column[i]);
    if (value < arc.start) value += kTwoPi;
    values[i] = value + shift;
  }
  return values;
}

const Arc& shortest(const std::vector<Arc>& arcs) {
  return *std::min_element(arcs.begin(), arcs.end(), [](const Arc& a, const Arc& b) { return a.length < b.length; });
}

// Every way of unwrapping a column worth weighing, the shortest arc first: the arcs no longer than
// pi + tolerance (two of them when the values sit in two clusters about pi apart), and the arc that does
// not pass +-pi. The last of arcs_holding() is that one: it runs from the least angle in [-pi, pi] to the
// greatest. A surface that does not pass through itself reaches +-pi only where two triangles lie on each
// other, so this arc is the way a crease that folds one way in some poses and the other way in others
// really turns, through flat, even where the way through +-pi is shorter.
std::vector<Eigen::VectorXd> unwrappings_within(const Eigen::Ref<const Eigen::VectorXd>& column, double tolerance) {
  const std::vector<Arc> arcs = arcs_holding(column);
  const Arc& best = shortest(arcs);
  std::vector<Eigen::VectorXd> unwrappings{values_on(column, best)};
  for (const Arc& arc : arcs) {
    const bool fold_free = &arc == &arcs.back();
    if (&arc != &best && (arc.length <= M_PI + tolerance || fold_free)) unwrappings.push_back(values_on(column, arc));
  }
  return unwrappings;
}

void check_neighbours(const std::vector<std::vector<int>>& neighbours, Eigen::Index columns, double tolerance) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    throw std::invalid_argument("unwrapping tolerance must be a finite number >= 0, got " + std::to_string(tolerance));
  }
  if (static_cast<Eigen::Index>(neighbours.size()) != columns) {
    throw std::invalid_argument("need one neighbour list per angle column (" + std::to_string(columns) + "), got " +
                                std::to_string(neighbours.size()));
  }
  for (std::size_t c = 0; c < neighbours.size(); ++c) {
    for (int d : neighbours[c]) {
      if (d < 0 || d >= columns || d == static_cast<int>(c)) {
        throw std::invalid_argument("column " + std::to_string(c) + " lists neighbour " + std::to_string(d) +
                                    ", not another column in [0, " + std::to_string(columns) + ")");
      }
      const auto& back = neighbours[d];
      if (std::find(back.begin(), back.end(), static_cast<int>(c)) == back.end()) {
        throw std::invalid_argument("column " + std::to_string(c) + " lists neighbour " + std::to_string(d) +
                                    ", which does not list it back");
      }
    }
  }
}

// Sum over the counted neighbours of the squared differences between the centred values of a candidate
// and of each neighbour's current column.
double disagreement(const Eigen::VectorXd& candidate, const Eigen::Ref<const RowMatrix>& angles,
                    const std::vector<int>& neighbours, const std::vector<char>& counted) {
  const Eigen::ArrayXd centred = candidate.array() - candidate.mean();
  double sum = 0.0;
  for (int d : neighbours) {
    if (counted[d]) sum += (centred - (angles.col(d).array() - angles.col(d).mean())).square().sum();
  }
  return sum;
}

// A column with several arcs to choose from, the shortest first.
struct OpenChoice {
  Eigen::Index column;
  std::vector<Eigen::VectorXd> unwrappings;
};

// Puts the column on its candidate of least disagreement with its counted neighbours (keeping the
// current one on ties); returns whether it changed.
bool choose(const OpenChoice& choice, Eigen::Ref<RowMatrix> angles, const std::vector<int>& neighbours,
            const std::vector<char>& counted) {
  double best = disagreement(angles.col(choice.column), angles, neighbours, counted);
  bool changed = false;
  for (const Eigen::VectorXd& candidate : choice.unwrappings) {
    const double score = disagreement(candidate, angles, neighbours, counted);
    if (score < best - 1e-12 * (1.0 + best)) {
      best = score;
      angles.col(choice.column) = candidate;
      changed = true;
    }
  }
  return changed;
}

// For every edge, the other interior edges of its triangles when it is interior itself (empty otherwise):
// the edges whose dihedral angles move with its own.
std::vector<std::vector<int>> edge_neighbours(const MeshTopology& topology) {
  std::vector<std::vector<int>> neighbours(topology.edge_count());
  for (int e : topology.interior_edges()) {
    for (int side = 0; side < 2; ++side) {
      const int t = topology.edge_triangles()(e, side);
      for (int k = 0; k < 3; ++k) {
        const int d = topology.triangle_edges()(t, k);
        const bool listed = std::find(neighbours[e].begin(), neighbours[e].end(), d) != neighbours[e].end();
        if (d != e && topology.edge_kinds()[d] == EdgeKind::Interior && !listed) neighbours[e].push_back(d);
      }
    }
  }
  return neighbours;
}

}  // namespace

void unwrap_angles_across_rows(Eigen::Ref<RowMatrix> angles) {
  if (angles.rows() < 1) return;
  for (Eigen::Index c = 0; c < angles.cols(); ++c) {
    const Eigen::VectorXd column = angles.col(c);
    angles.col(c) = values_on(column, shortest(arcs_holding(column)));
  }
}

void unwrap_angles_consistently(Eigen::Ref<RowMatrix> angles, const std::vector<std::vector<int>>& neighbours,
                                double tolerance) {
  check_neighbours(neighbours, angles.cols(), tolerance);
  if (angles.rows() < 1) return;
  std::vector<OpenChoice> open_choices;
  std::vector<char> decided(angles.cols(), 1);
  for (Eigen::Index c = 0; c < angles.cols(); ++c) {
    std::vector<Eigen::VectorXd> unwrappings = unwrappings_within(angles.col(c), tolerance);
    angles.col(c) = unwrappings.front();
    if (unwrappings.size() > 1 && !neighbours[c].empty()) {
      open_choices.push_back({c, std::move(unwrappings)});
      decided[c] = 0;
    }
  }
  // Waves outward from the columns with one arc: a column next to decided ones follows them, so that a
  // whole fold takes the way its surroundings turn rather than whichever way most of it happens to.
  for (bool spreading = true; spreading;) {
    std::vector<const OpenChoice*> wave;
    for (const OpenChoice& choice : open_choices) {
      const auto& around = neighbours[choice.column];
      const bool touches = std::any_of(around.begin(), around.end(), [&](int d) { return decided[d] != 0; });
      if (!decided[choice.column] && touches) wave.push_back(&choice);
    }
    for (const OpenChoice* choice : wave) choose(*choice, angles, neighbours[choice->column], decided);
    for (const OpenChoice* choice : wave) decided[choice->column] = 1;
    spreading = !wave.empty();
  }
  // Then edge by edge against all neighbours until no choice changes. Each change lowers the total
  // disagreement over neighbour pairs (the lists are symmetric), so the passes end; the cap only
  // guards against rounding ties.
  const std::vector<char> everyone(angles.cols(), 1);
  constexpr int kMostPasses = 100;
  for (int pass = 0; pass < kMostPasses; ++pass) {
    bool changed = false;
    for (const OpenChoice& choice : open_choices) changed |= choose(choice, angles, neighbours[choice.column], everyone);
    if (!changed) break;
  }
}

RowMatrix pose_features(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& poses) {
  const int V = topology.vertex_count();
  const int E = topology.edge_count();
  if (poses.rows() < 1) throw std::invalid_argument("pose_features needs at least one pose");
  if (poses.cols() != 3 * static_cast<Eigen::Index>(V)) {
    throw std::invalid_argument("each pose must hold 3 x " + std::to_string(V) + " coordinates, got " +
                                std::to_string(poses.cols()));
  }
  RowMatrix features(poses.rows(), 2 * E);
  for (Eigen::Index j = 0; j < poses.rows(); ++j) {
    const std::string pose = "pose " + std::to_string(j);
    if (!poses.row(j).allFinite()) throw std::invalid_argument(pose + " holds a NaN or infinite coordinate");
    Eigen::Map<const Points> positions(poses.row(j).data(), V, 3);
    require_computable(positions, (pose + " positions").c_str());
    features.row(j) = mesh_features(topology, positions).transpose();
  }
  unwrap_angles_consistently(features.leftCols(E), edge_neighbours(topology));
  // Folds past +-pi that leave some vertex ring closed differently by two poses go back within [-pi, pi]
  // where that closes the rings alike: a blend of such poses passes a half turn there (core/ring_holonomy.h).
  detail::take_fold_free_arcs_where_rings_agree(topology, features);
  return features;
}

}  // namespace shape_manifold
