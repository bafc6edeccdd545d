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

// Groups of boundary vertices within `tolerance` of each other in every keyframe: parent[v] leads to the
// group's lowest vertex (union-find), v itself where v is in none.
std::vector<int> coincident_groups(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes, double tolerance) {
  const int V = topology.vertex_count();
  std::vector<int> parent(static_cast<std::size_t>(V));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> on_boundary(static_cast<std::size_t>(V), 0);
  for (int e = 0; e < topology.edge_count(); ++e) {
    if (topology.edge_kinds()[static_cast<std::size_t>(e)] != EdgeKind::Boundary) continue;
    on_boundary[static_cast<std::size_t>(topology.edges()(e, 0))] = on_boundary[static_cast<std::size_t>(topology.edges()(e, 1))] = 1;
  }
  // Grid cells of the tolerance's size in keyframe 0: copies lie in the same cell or next to it.
  const Eigen::Map<const Points> rest = pose(keyframes, 0);
  const auto cell_of = [&](int v) {
    std::array<std::int64_t, 3> cell{};
    for (int k = 0; k < 3; ++k) cell[static_cast<std::size_t>(k)] = static_cast<std::int64_t>(std::floor(rest(v, k) / tolerance));
    return cell;
  };
  std::map<std::array<std::int64_t, 3>, std::vector<int>> cells;
  for (int v = 0; v < V; ++v) {
    if (on_boundary[static_cast<std::size_t>(v)]) cells[cell_of(v)].push_back(v);
  }
  const auto coincide = [&](int a, int b) {
    for (Eigen::Index j = 0; j < keyframes.rows(); ++j) {
      const Eigen::Map<const Points> positions = pose(keyframes, j);
      if ((positions.row(a) - positions.row(b)).norm() > tolerance) return false;
    }
    return true;
  };
  for (const auto& [cell, members] : cells) {
    for (int a : members) {
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const auto next = cells.find({cell[0] + dx, cell[1] + dy, cell[2] + dz});
            if (next == cells.end()) continue;
            for (int b : next->second) {
              if (b <= a || !coincide(a, b)) continue;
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
// they do not share coincide too, as the two sides of a double-sided card do.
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
  const int a = apex(first, second), b = apex(second, first);
  for (Eigen::Index j = 0; j < keyframes.rows(); ++j) {
    if ((pose(keyframes, j).row(a) - pose(keyframes, j).row(b)).norm() > tolerance) return false;
  }
  return true;
}

// One check of the groups: marks in `apart` the leaders of groups to set apart (a copy sharing a triangle
// with another, a joined edge that is not two boundary edges of triangles that are not back to back
// becoming one, or no joined edge at all). Returns whether it marked any.
bool groups_to_set_apart(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes, const std::vector<int>& group,
                         double tolerance, std::vector<char>& apart) {
  const int V = topology.vertex_count();
  std::vector<int> members(static_cast<std::size_t>(V), 0);
  for (int leader : group) ++members[static_cast<std::size_t>(leader)];
  const auto grouped = [&](int leader) { return members[static_cast<std::size_t>(leader)] > 1; };
  apart.assign(static_cast<std::size_t>(V), 0);
  std::vector<char> closes_a_seam(static_cast<std::size_t>(V), 0);
  const Triangles& triangles = topology.triangles();
  for (int t = 0; t < topology.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = group[static_cast<std::size_t>(triangles(t, k))], b = group[static_cast<std::size_t>(triangles(t, (k + 1) % 3))];
      if (a == b) apart[static_cast<std::size_t>(a)] = 1;
    }
  }
  // The input edges that become each welded edge with a grouped end.
  std::unordered_map<std::int64_t, std::vector<int>> joined;
  for (int e = 0; e < topology.edge_count(); ++e) {
    const int a = group[static_cast<std::size_t>(topology.edges()(e, 0))], b = group[static_cast<std::size_t>(topology.edges()(e, 1))];
    if (a != b && (grouped(a) || grouped(b))) joined[static_cast<std::int64_t>(std::min(a, b)) * V + std::max(a, b)].push_back(e);
  }
  for (const auto& [key, edges] : joined) {
    if (edges.size() < 2) continue;
    bool closes = edges.size() == 2;
    for (int e : edges) closes = closes && topology.edge_kinds()[static_cast<std::size_t>(e)] == EdgeKind::Boundary;
    closes = closes && !back_to_back(keyframes, triangles, topology.edge_triangles()(edges[0], 0),
                                     topology.edge_triangles()(edges[1], 0), group, tolerance);
    std::vector<char>& mark = closes ? closes_a_seam : apart;
    mark[static_cast<std::size_t>(key / V)] = mark[static_cast<std::size_t>(key % V)] = 1;
  }
  bool any = false;
  for (int v = 0; v < V; ++v) {
    char& marked = apart[static_cast<std::size_t>(v)];
    if (grouped(v) && group[static_cast<std::size_t>(v)] == v && !closes_a_seam[static_cast<std::size_t>(v)]) marked = 1;
    if (!grouped(v)) marked = 0;
    any = any || marked;
  }
  return any;
}

}  // namespace

std::unique_ptr<const SeamWeld> SeamWeld::find(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes) {
  const double edge = mean_edge_length(topology, pose(keyframes, 0));
  if (!(edge > 0.0) || topology.report().boundary_edge_count == 0) return nullptr;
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
  return std::unique_ptr<const SeamWeld>(new SeamWeld(topology, keyframes, std::move(welded_of), count));
}

namespace {

MeshTopology welded_topology(const MeshTopology& input, const std::vector<int>& welded_of, int count) {
  Triangles triangles = input.triangles();
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    for (int k = 0; k < 3; ++k) triangles(t, k) = welded_of[static_cast<std::size_t>(triangles(t, k))];
  }
  return MeshTopology::from_triangles(count, triangles);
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
