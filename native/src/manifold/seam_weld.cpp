#include "manifold/seam_weld.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <unordered_map>
#include <utility>

namespace shape_manifold::detail {

namespace {

// How many times the seams are checked again after copies that cannot be joined were set apart, before
// the mesh is left as it is.
constexpr int kPasses = 8;

int root_of(std::vector<int>& parent, int v) {
  while (parent[static_cast<std::size_t>(v)] != v) {
    int& up = parent[static_cast<std::size_t>(v)];
    up = parent[static_cast<std::size_t>(up)];
    v = up;
  }
  return v;
}

Eigen::Map<const Points> pose(const Eigen::Ref<const RowMatrix>& keyframes, Eigen::Index j) {
  return Eigen::Map<const Points>(keyframes.row(j).data(), keyframes.cols() / 3, 3);
}

// Whether vertices a and b lie within `tolerance` of each other in every keyframe.
bool coincide(const Eigen::Ref<const RowMatrix>& keyframes, int a, int b, double tolerance) {
  for (Eigen::Index j = 0; j < keyframes.rows(); ++j) {
    const Eigen::Map<const Points> positions = pose(keyframes, j);
    if ((positions.row(a) - positions.row(b)).norm() > tolerance) return false;
  }
  return true;
}

void unite(std::vector<int>& parent, int a, int b) {
  const int ra = root_of(parent, a), rb = root_of(parent, b);
  parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
}

// Each vertex's place: the lowest of the vertices within `tolerance` of it in every keyframe (union-find
// over grid cells of the tolerance's size in keyframe 0, where such vertices lie in the same cell or
// next to it).
std::vector<int> coincident_places(const Eigen::Ref<const RowMatrix>& keyframes, double tolerance) {
  const int V = static_cast<int>(keyframes.cols() / 3);
  std::vector<int> place(static_cast<std::size_t>(V));
  std::iota(place.begin(), place.end(), 0);
  const Eigen::Map<const Points> rest = pose(keyframes, 0);
  const auto cell_of = [&](int v) {
    std::array<std::int64_t, 3> cell{};
    for (int k = 0; k < 3; ++k) {   // cells beyond +-2^62 tolerances lump together (coincide() still decides)
      cell[static_cast<std::size_t>(k)] = static_cast<std::int64_t>(std::clamp(std::floor(rest(v, k) / tolerance), -0x1p62, 0x1p62));
    }
    return cell;
  };
  std::map<std::array<std::int64_t, 3>, std::vector<int>> cells;
  for (int v = 0; v < V; ++v) cells[cell_of(v)].push_back(v);
  for (const auto& [cell, members] : cells) {
    for (int a : members) {
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const auto next = cells.find({cell[0] + dx, cell[1] + dy, cell[2] + dz});
            if (next == cells.end()) continue;
            for (int b : next->second) {
              if (b > a && coincide(keyframes, a, b, tolerance)) unite(place, a, b);
            }
          }
        }
      }
    }
  }
  for (int v = 0; v < V; ++v) place[static_cast<std::size_t>(v)] = root_of(place, v);
  return place;
}

// Unit normal of each triangle in keyframe 0 (0 for a triangle without area).
std::vector<Eigen::Vector3d> triangle_normals(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes) {
  const Eigen::Map<const Points> rest = pose(keyframes, 0);
  std::vector<Eigen::Vector3d> normals;
  for (int t = 0; t < topology.triangle_count(); ++t) {
    const Eigen::Vector3d a = rest.row(topology.triangles()(t, 0)).transpose();
    const Eigen::Vector3d n = (rest.row(topology.triangles()(t, 1)).transpose() - a).cross(rest.row(topology.triangles()(t, 2)).transpose() - a);
    normals.push_back(n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero());
  }
  return normals;
}

// A boundary edge as its triangle runs it.
struct Rim {
  int from;
  int to;
  int triangle;
};

// The joins that close seams and collapse edges of no length (union-find; each vertex leads to its
// group's lowest): the ends of an edge whose ends are at one place (`place`), and the ends of two boundary
// edges at the same places that their triangles run opposite ways. Where an edge could pair with several
// there (a double-sided card cut into quads, each side's edges lying on the other's), it pairs with the one
// whose triangle faces most its own way, if that one does so by kClearly more than the next and chooses it
// too; an edge with no clear partner is left as it is.
std::vector<int> seam_groups(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes,
                             const std::vector<int>& place) {
  constexpr double kClearly = 0.5;   // in cosines of the angle between the triangles' normals
  const int V = topology.vertex_count();
  std::vector<int> group(static_cast<std::size_t>(V));
  std::iota(group.begin(), group.end(), 0);
  const auto at = [&](int v) { return place[static_cast<std::size_t>(v)]; };
  std::unordered_map<std::int64_t, std::vector<Rim>> rims;   // by the places of their ends
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int from = topology.triangles()(t, k), to = topology.triangles()(t, (k + 1) % 3);
      if (at(from) == at(to)) {
        unite(group, from, to);
      } else if (topology.edge_kinds()[static_cast<std::size_t>(topology.triangle_edges()(t, k))] == EdgeKind::Boundary) {
        rims[static_cast<std::int64_t>(std::min(at(from), at(to))) * V + std::max(at(from), at(to))].push_back({from, to, t});
      }
    }
  }
  const std::vector<Eigen::Vector3d> normals = triangle_normals(topology, keyframes);
  for (const auto& [key, around] : rims) {
    const std::size_t count = around.size();
    std::vector<int> choice(count, -1);
    for (std::size_t i = 0; i < count; ++i) {
      double best = -2.0, next = -2.0;
      for (std::size_t j = 0; j < count; ++j) {
        if (j == i || at(around[i].from) != at(around[j].to)) continue;   // the same way round
        const double facing = normals[static_cast<std::size_t>(around[i].triangle)].dot(normals[static_cast<std::size_t>(around[j].triangle)]);
        if (facing > best) next = best, best = facing, choice[i] = static_cast<int>(j);
        else next = std::max(next, facing);
      }
      if (next > -2.0 && best - next <= kClearly) choice[i] = -1;
    }
    for (std::size_t i = 0; i < count; ++i) {
      const int j = choice[i];
      if (j <= static_cast<int>(i) || choice[static_cast<std::size_t>(j)] != static_cast<int>(i)) continue;
      unite(group, around[i].from, around[static_cast<std::size_t>(j)].to);
      unite(group, around[i].to, around[static_cast<std::size_t>(j)].from);
    }
  }
  for (int v = 0; v < V; ++v) group[static_cast<std::size_t>(v)] = root_of(group, v);
  return group;
}

// Every vertex in a group of its own.
std::vector<int> place_apart(std::size_t count) {
  std::vector<int> group(count);
  std::iota(group.begin(), group.end(), 0);
  return group;
}

// The places (`place`) of more than one vertex that the weld (`welded_of`) leaves on more than one
// welded vertex: their vertices, which the frames put at their mean.
std::vector<std::vector<int>> tied_places(const std::vector<int>& place, const std::vector<int>& welded_of) {
  std::map<int, std::vector<int>> members;
  for (std::size_t v = 0; v < place.size(); ++v) members[place[v]].push_back(static_cast<int>(v));
  std::vector<std::vector<int>> ties;
  for (auto& entry : members) {
    std::vector<int>& vertices = entry.second;
    const int welded = welded_of[static_cast<std::size_t>(entry.first)];
    const bool apart = std::any_of(vertices.begin(), vertices.end(),
                                   [&](int v) { return welded_of[static_cast<std::size_t>(v)] != welded; });
    if (apart) ties.push_back(std::move(vertices));
  }
  return ties;
}

// Sets the vertices of the groups whose leaders are marked in `apart` apart again.
void set_apart(std::vector<int>& group, const std::vector<char>& apart) {
  for (std::size_t v = 0; v < group.size(); ++v) {
    if (apart[static_cast<std::size_t>(group[v])]) group[v] = static_cast<int>(v);
  }
}

// A side of a triangle after welding: the triangle, which of its sides, and the input edge it was.
struct Side {
  int triangle;
  int side;
  int edge;
};

// One check of the groups: marks in `apart` the leaders of groups to set apart, and returns whether it
// marked any. A group is kept where it closes a seam or collapses an edge of no length: it is the end of
// an edge that two triangles from different input edges come to share, or the triangles round a collapsed
// edge (which have no area) drop out. It is set apart where an edge it ends would have more than two
// triangles, or two that run it the same way, and where it does neither.
bool groups_to_set_apart(const MeshTopology& topology, const std::vector<int>& group, std::vector<char>& apart) {
  const int V = topology.vertex_count();
  std::vector<int> members(static_cast<std::size_t>(V), 0);
  for (int leader : group) ++members[static_cast<std::size_t>(leader)];
  const auto grouped = [&](int leader) { return members[static_cast<std::size_t>(leader)] > 1; };
  const auto welded = [&](int t, int k) { return group[static_cast<std::size_t>(topology.triangles()(t, k % 3))]; };
  apart.assign(static_cast<std::size_t>(V), 0);
  std::vector<char> joins(static_cast<std::size_t>(V), 0);
  std::unordered_map<std::int64_t, std::vector<Side>> sides;   // by welded edge, for edges with a grouped end
  for (int t = 0; t < topology.triangle_count(); ++t) {
    bool collapsed = false;
    for (int k = 0; k < 3; ++k) {
      if (welded(t, k) != welded(t, k + 1)) continue;
      collapsed = true;
      joins[static_cast<std::size_t>(welded(t, k))] = 1;
    }
    for (int k = 0; k < 3 && !collapsed; ++k) {
      const int a = welded(t, k), b = welded(t, k + 1);
      if (grouped(a) || grouped(b)) sides[static_cast<std::int64_t>(std::min(a, b)) * V + std::max(a, b)].push_back({t, k, topology.triangle_edges()(t, k)});
    }
  }
  for (const auto& [key, around] : sides) {
    const int a = static_cast<int>(key / V), b = static_cast<int>(key % V);
    bool fits = around.size() <= 2;
    if (fits && around.size() == 2) {
      const Side& first = around[0];
      const Side& second = around[1];
      fits = welded(first.triangle, first.side) != welded(second.triangle, second.side);   // run it opposite ways
      if (fits && first.edge != second.edge) joins[static_cast<std::size_t>(a)] = joins[static_cast<std::size_t>(b)] = 1;
    }
    if (!fits) apart[static_cast<std::size_t>(a)] = apart[static_cast<std::size_t>(b)] = 1;
  }
  bool any = false;
  for (int v = 0; v < V; ++v) {
    char& marked = apart[static_cast<std::size_t>(v)];
    if (grouped(v) && group[static_cast<std::size_t>(v)] == v && !joins[static_cast<std::size_t>(v)]) marked = 1;
    if (!grouped(v)) marked = 0;
    any = any || marked;
  }
  return any;
}

}  // namespace

std::unique_ptr<const SeamWeld> SeamWeld::find(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes) {
  const double edge = mean_edge_length(topology, pose(keyframes, 0));
  if (!(edge > 0.0)) return nullptr;
  const std::vector<int> place = coincident_places(keyframes, kCoincident * edge);
  std::vector<int> group = seam_groups(topology, keyframes, place);
  std::vector<char> apart;
  for (int pass = 0; groups_to_set_apart(topology, group, apart); ++pass) {
    if (pass + 1 == kPasses) group = place_apart(place.size());
    else set_apart(group, apart);
  }
  std::vector<int> welded_of(group.size());
  int count = 0;
  for (std::size_t v = 0; v < group.size(); ++v) {
    welded_of[v] = group[v] == static_cast<int>(v) ? count++ : welded_of[static_cast<std::size_t>(group[v])];
  }
  std::vector<std::vector<int>> ties = tied_places(place, welded_of);
  if (count == topology.vertex_count() && ties.empty()) return nullptr;
  std::unique_ptr<const SeamWeld> weld(new SeamWeld(topology, keyframes, welded_of, count, ties));
  // Pieces joined at two seams of which one turns them over would make a one-sided surface.
  if (weld->topology().report().seam_edge_count > topology.report().seam_edge_count) {
    std::iota(welded_of.begin(), welded_of.end(), 0);
    weld.reset(new SeamWeld(topology, keyframes, welded_of, topology.vertex_count(), tied_places(place, welded_of)));
  }
  return weld;
}

namespace {

// The input's triangles on the welded vertices, but for those a collapsed edge of no length takes out.
MeshTopology welded_topology(const MeshTopology& input, const std::vector<int>& welded_of, int count) {
  Triangles triangles(input.triangle_count(), 3);
  Eigen::Index kept = 0;
  for (Eigen::Index t = 0; t < input.triangles().rows(); ++t) {
    for (int k = 0; k < 3; ++k) triangles(kept, k) = welded_of[static_cast<std::size_t>(input.triangles()(t, k))];
    const auto corner = triangles.row(kept);
    if (corner[0] != corner[1] && corner[1] != corner[2] && corner[2] != corner[0]) ++kept;
  }
  return MeshTopology::from_triangles(count, triangles.topRows(kept));
}

}  // namespace

SeamWeld::SeamWeld(const MeshTopology& input, const Eigen::Ref<const RowMatrix>& keyframes, std::vector<int> welded_of,
                   int welded_count, std::vector<std::vector<int>> ties)
    : input_(input),
      input_keyframes_(keyframes),
      welded_of_(std::move(welded_of)),
      ties_(std::move(ties)),
      welded_(welded_topology(input, welded_of_, welded_count)),
      keyframes_(RowMatrix::Zero(keyframes.rows(), 3 * static_cast<Eigen::Index>(welded_count))) {
  Eigen::VectorXd copies = Eigen::VectorXd::Zero(welded_count);
  for (int w : welded_of_) copies[w] += 1.0;
  for (std::size_t v = 0; v < welded_of_.size(); ++v) {
    const Eigen::Index w = welded_of_[v];
    keyframes_.middleCols(3 * w, 3) += keyframes.middleCols(3 * static_cast<Eigen::Index>(v), 3) / copies[w];
  }
  std::vector<char> moved(welded_of_.size(), 0);
  for (std::size_t v = 0; v < welded_of_.size(); ++v) moved[v] = copies[welded_of_[v]] > 1.0;
  for (const std::vector<int>& tie : ties_) {
    for (int v : tie) moved[static_cast<std::size_t>(v)] = 1;
  }
  for (std::size_t v = 0; v < moved.size(); ++v) {
    if (moved[v]) moved_.push_back(static_cast<int>(v));
  }
  offsets_.resize(keyframes.rows(), 3 * static_cast<Eigen::Index>(moved_.size()));
  for (Eigen::Index j = 0; j < keyframes.rows(); ++j) {
    const Points at = placed(Eigen::Map<const Points>(keyframes_.row(j).data(), welded_count, 3));
    for (std::size_t k = 0; k < moved_.size(); ++k) {
      const Eigen::Index v = moved_[k];
      offsets_.block<1, 3>(j, 3 * static_cast<Eigen::Index>(k)) = keyframes.block<1, 3>(j, 3 * v) - at.row(v);
    }
  }
}

int SeamWeld::joined_count() const {
  int count = input_.vertex_count() - welded_.vertex_count();
  for (const std::vector<int>& tie : ties_) {
    std::vector<int> welded;
    for (int v : tie) welded.push_back(welded_of_[static_cast<std::size_t>(v)]);
    std::sort(welded.begin(), welded.end());
    count += static_cast<int>(std::unique(welded.begin(), welded.end()) - welded.begin()) - 1;
  }
  return count;
}

RowMatrix SeamWeld::expand_rows(const RowMatrix& frames, const RowMatrix& weights) const {
  RowMatrix out(frames.rows(), 3 * static_cast<Eigen::Index>(welded_of_.size()));
  for (Eigen::Index f = 0; f < frames.rows(); ++f) {
    Eigen::Map<Points> frame(out.row(f).data(), out.cols() / 3, 3);
    frame = expand(Eigen::Map<const Points>(frames.row(f).data(), frames.cols() / 3, 3), weights.row(f).transpose());
  }
  return out;
}

Points SeamWeld::placed(const Eigen::Ref<const Points>& positions) const {
  Points out(static_cast<Eigen::Index>(welded_of_.size()), 3);
  for (std::size_t v = 0; v < welded_of_.size(); ++v) out.row(static_cast<Eigen::Index>(v)) = positions.row(welded_of_[v]);
  for (const std::vector<int>& tie : ties_) {
    Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
    for (int v : tie) mean += out.row(v);
    mean /= static_cast<double>(tie.size());
    for (int v : tie) out.row(v) = mean;
  }
  return out;
}

Points SeamWeld::expand(const Eigen::Ref<const Points>& positions, const Eigen::Ref<const Eigen::VectorXd>& weights) const {
  Points out = placed(positions);
  const Eigen::RowVectorXd offsets = weights.transpose() * offsets_;
  for (std::size_t k = 0; k < moved_.size(); ++k) out.row(moved_[k]) += offsets.segment<3>(3 * static_cast<Eigen::Index>(k));
  return out;
}

}  // namespace shape_manifold::detail
