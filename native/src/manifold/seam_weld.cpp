#include "manifold/seam_weld.h"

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

// Groups of vertices on boundary edges or on edges of no length (within `tolerance` in every keyframe)
// that lie within `tolerance` of each other in every keyframe: parent[v] leads to the group's lowest
// vertex (union-find), v itself where v is in none.
std::vector<int> coincident_groups(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes, double tolerance) {
  const int V = topology.vertex_count();
  std::vector<int> parent(static_cast<std::size_t>(V));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> candidate(static_cast<std::size_t>(V), 0);
  for (int e = 0; e < topology.edge_count(); ++e) {
    const int a = topology.edges()(e, 0), b = topology.edges()(e, 1);
    if (topology.edge_kinds()[static_cast<std::size_t>(e)] == EdgeKind::Boundary || coincide(keyframes, a, b, tolerance)) {
      candidate[static_cast<std::size_t>(a)] = candidate[static_cast<std::size_t>(b)] = 1;
    }
  }
  // Grid cells of the tolerance's size in keyframe 0: copies lie in the same cell or next to it.
  const Eigen::Map<const Points> rest = pose(keyframes, 0);
  const auto cell_of = [&](int v) {
    std::array<std::int64_t, 3> cell{};
    for (int k = 0; k < 3; ++k) {   // cells beyond +-2^62 tolerances lump together (coincide() still decides)
      cell[static_cast<std::size_t>(k)] = static_cast<std::int64_t>(std::clamp(std::floor(rest(v, k) / tolerance), -0x1p62, 0x1p62));
    }
    return cell;
  };
  std::map<std::array<std::int64_t, 3>, std::vector<int>> cells;
  for (int v = 0; v < V; ++v) {
    if (candidate[static_cast<std::size_t>(v)]) cells[cell_of(v)].push_back(v);
  }
  for (const auto& [cell, members] : cells) {
    for (int a : members) {
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const auto next = cells.find({cell[0] + dx, cell[1] + dy, cell[2] + dz});
            if (next == cells.end()) continue;
            for (int b : next->second) {
              if (b <= a || !coincide(keyframes, a, b, tolerance)) continue;
              const int ra = root_of(parent, a), rb = root_of(parent, b);
              parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
            }
          }
        }
      }
    }
  }
  for (int v = 0; v < V; ++v) parent[static_cast<std::size_t>(v)] = root_of(parent, v);
  return parent;
}

// Sets the vertices of the groups whose leaders are marked in `apart` apart again.
void set_apart(std::vector<int>& group, const std::vector<char>& apart) {
  for (std::size_t v = 0; v < group.size(); ++v) {
    if (apart[static_cast<std::size_t>(group[v])]) group[v] = static_cast<int>(v);
  }
}

// Whether triangles `first` and `second` (of the input) lie back to back in every keyframe: the corners
// they do not share after welding (`group`) coincide too, as the two sides of a double-sided card do.
bool back_to_back(const Eigen::Ref<const RowMatrix>& keyframes, const Triangles& triangles, int first, int second,
                  const std::vector<int>& group, double tolerance) {
  const auto apex = [&](int t, int other) {
    for (int k = 0; k < 3; ++k) {
      const int v = triangles(t, k);
      bool shared = false;
      for (int l = 0; l < 3; ++l) shared = shared || group[static_cast<std::size_t>(v)] == group[static_cast<std::size_t>(triangles(other, l))];
      if (!shared) return v;
    }
    return triangles(t, 0);
  };
  return coincide(keyframes, apex(first, second), apex(second, first), tolerance);
}

// A side of a triangle after welding: the triangle, which of its sides, and the input edge it was.
struct Side {
  int triangle;
  int side;
  int edge;
};

// One check of the groups: marks in `apart` the leaders of groups to set apart, and returns whether it
// marked any. A group is kept where it closes a seam or collapses an edge of no length: it is the end of
// an edge that two triangles from different input edges come to share (not lying back to back), or the
// triangles round a collapsed edge (which have no area) drop out. It is set apart where an edge it ends
// would have more than two triangles, or two of one piece that run it the same way, and where it does
// neither.
bool groups_to_set_apart(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes, const std::vector<int>& group,
                         double tolerance, std::vector<char>& apart) {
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
      if (welded(t, k) == welded(t, k + 1)) collapsed = joins[static_cast<std::size_t>(welded(t, k))] = 1;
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
      // The triangles run the edge opposite ways, or come from pieces whose orientations are the input's
      // to choose (the welded topology orients them alike).
      fits = welded(first.triangle, first.side) != welded(second.triangle, second.side) ||
             topology.vertex_piece()[static_cast<std::size_t>(topology.triangles()(first.triangle, 0))] !=
                 topology.vertex_piece()[static_cast<std::size_t>(topology.triangles()(second.triangle, 0))];
      if (fits && first.edge != second.edge) {
        fits = !back_to_back(keyframes, topology.triangles(), first.triangle, second.triangle, group, tolerance);
        if (fits) joins[static_cast<std::size_t>(a)] = joins[static_cast<std::size_t>(b)] = 1;
      }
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
  const double tolerance = kCoincident * edge;
  std::vector<int> group = coincident_groups(topology, keyframes, tolerance);
  std::vector<char> apart;
  int pass = 0;
  while (groups_to_set_apart(topology, keyframes, group, tolerance, apart)) {
    if (++pass == kPasses) return nullptr;
    set_apart(group, apart);
  }
  std::vector<int> welded_of(group.size());
  int count = 0;
  for (std::size_t v = 0; v < group.size(); ++v) {
    welded_of[v] = group[v] == static_cast<int>(v) ? count++ : welded_of[static_cast<std::size_t>(group[v])];
  }
  if (count == topology.vertex_count()) return nullptr;
  std::unique_ptr<const SeamWeld> weld(new SeamWeld(topology, keyframes, std::move(welded_of), count));
  // Pieces joined at two seams of which one turns them over would make a one-sided surface.
  if (weld->topology().report().seam_edge_count > topology.report().seam_edge_count) return nullptr;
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

SeamWeld::SeamWeld(const MeshTopology& input, const Eigen::Ref<const RowMatrix>& keyframes, std::vector<int> welded_of, int welded_count)
    : input_(input),
      input_keyframes_(keyframes),
      welded_of_(std::move(welded_of)),
      welded_(welded_topology(input, welded_of_, welded_count)),
      keyframes_(RowMatrix::Zero(keyframes.rows(), 3 * static_cast<Eigen::Index>(welded_count))) {
  Eigen::VectorXd copies = Eigen::VectorXd::Zero(welded_count);
  for (int w : welded_of_) copies[w] += 1.0;
  for (std::size_t v = 0; v < welded_of_.size(); ++v) {
    const Eigen::Index w = welded_of_[v];
    keyframes_.middleCols(3 * w, 3) += keyframes.middleCols(3 * static_cast<Eigen::Index>(v), 3) / copies[w];
  }
}

RowMatrix SeamWeld::expand_rows(const RowMatrix& frames) const {
  RowMatrix out(frames.rows(), 3 * static_cast<Eigen::Index>(welded_of_.size()));
  for (std::size_t v = 0; v < welded_of_.size(); ++v) {
    out.middleCols(3 * static_cast<Eigen::Index>(v), 3) = frames.middleCols(3 * static_cast<Eigen::Index>(welded_of_[v]), 3);
  }
  return out;
}

Points SeamWeld::expand(const Eigen::Ref<const Points>& positions) const {
  Points out(static_cast<Eigen::Index>(welded_of_.size()), 3);
  for (std::size_t v = 0; v < welded_of_.size(); ++v) out.row(static_cast<Eigen::Index>(v)) = positions.row(welded_of_[v]);
  return out;
}

}  // namespace shape_manifold::detail
