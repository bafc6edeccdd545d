#include "shape_manifold/mesh_topology.h"

#include <algorithm>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <string>

namespace shape_manifold {
namespace {

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

void check_polygon(int polygon, const int* corners, int size, int vertex_count) {
  if (size < 3) {
    throw std::invalid_argument("polygon " + std::to_string(polygon) + " has " + std::to_string(size) +
                                " corners; a face needs at least 3");
  }
  for (int k = 0; k < size; ++k) {
    const int v = corners[k];
    if (v < 0 || v >= vertex_count) {
      throw std::invalid_argument("polygon " + std::to_string(polygon) + " uses vertex index " +
                                  std::to_string(v) + ", outside [0, " + std::to_string(vertex_count) +
                                  ")");
    }
    for (int j = 0; j < k; ++j) {
      if (corners[j] == v) {
        throw std::invalid_argument("polygon " + std::to_string(polygon) + " uses vertex " +
                                    std::to_string(v) + " twice");
      }
    }
  }
}

// Side k of a triangle runs from corner k to corner (k + 1) % 3.
int side_of(const Triangles& triangle_edges, int t, int e) {
  for (int k = 0; k < 3; ++k) {
    if (triangle_edges(t, k) == e) return k;
  }
  return -1;
}

struct UnionFind {
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
  std::vector<int> parent;
};

}  // namespace

MeshTopology MeshTopology::from_polygons(int vertex_count, const std::vector<int>& corner_vertices,
                                         const std::vector<int>& polygon_sizes) {
  if (vertex_count < 1) throw std::invalid_argument("a mesh needs at least one vertex");
  if (polygon_sizes.empty()) throw std::invalid_argument("a mesh needs at least one face");
  std::size_t total = 0;
  for (int s : polygon_sizes) total += static_cast<std::size_t>(std::max(s, 0));
  if (total != corner_vertices.size()) {
    throw std::invalid_argument("polygon sizes add up to " + std::to_string(total) + " corners but " +
                                std::to_string(corner_vertices.size()) + " corner indices were given");
  }
  std::vector<int> triangle_vertices;
  std::vector<int> triangle_polygon;
  triangle_vertices.reserve(3 * total);
  std::size_t offset = 0;
  for (int p = 0; p < static_cast<int>(polygon_sizes.size()); ++p) {
    const int size = polygon_sizes[p];
    const int* corners = corner_vertices.data() + offset;
    check_polygon(p, corners, size, vertex_count);
    for (int k = 1; k + 1 < size; ++k) {  // fan from the first corner: same for every pose
      triangle_vertices.insert(triangle_vertices.end(), {corners[0], corners[k], corners[k + 1]});
      triangle_polygon.push_back(p);
    }
    offset += static_cast<std::size_t>(size);
  }
  MeshTopology topology;
  topology.build(vertex_count, std::move(triangle_vertices), std::move(triangle_polygon),
                 static_cast<int>(polygon_sizes.size()));
  return topology;
}

MeshTopology MeshTopology::from_triangles(int vertex_count, const Eigen::Ref<const Triangles>& triangles) {
  std::vector<int> corners(triangles.data(), triangles.data() + triangles.size());
  return from_polygons(vertex_count, corners, std::vector<int>(triangles.rows(), 3));
}

void MeshTopology::build(int vertex_count, std::vector<int> triangle_vertices,
                         std::vector<int> triangle_polygon, int polygon_count) {
  vertex_count_ = vertex_count;
  triangles_ = Eigen::Map<const Triangles>(triangle_vertices.data(),
                                           static_cast<Eigen::Index>(triangle_vertices.size() / 3), 3);
  triangle_polygon_ = std::move(triangle_polygon);
  report_.vertex_count = vertex_count;
  report_.polygon_count = polygon_count;
  report_.triangle_count = triangle_count();
  build_edges();
  orient_triangles();
  classify_edges();
  find_pieces();
}

void MeshTopology::build_edges() {
  const int T = triangle_count();
  std::vector<std::pair<std::uint64_t, int>> sides(3 * static_cast<std::size_t>(T));
  for (int t = 0; t < T; ++t) {
    for (int k = 0; k < 3; ++k) sides[3 * t + k] = {edge_key(triangles_(t, k), triangles_(t, (k + 1) % 3)), 3 * t + k};
  }
  std::sort(sides.begin(), sides.end());
  triangle_edges_.resize(T, 3);
  std::vector<std::uint64_t> keys;
  edge_face_offsets_.assign(1, 0);
  edge_faces_.clear();
  for (std::size_t i = 0; i < sides.size(); ++i) {
    if (i == 0 || sides[i].first != sides[i - 1].first) {
      keys.push_back(sides[i].first);
      edge_face_offsets_.push_back(edge_face_offsets_.back());
    }
    const int e = static_cast<int>(keys.size()) - 1;
    triangle_edges_(sides[i].second / 3, sides[i].second % 3) = e;
    edge_faces_.push_back(sides[i].second / 3);  // ascending triangle order within an edge
    ++edge_face_offsets_.back();
  }
  edges_.resize(static_cast<Eigen::Index>(keys.size()), 2);
  for (std::size_t e = 0; e < keys.size(); ++e) {
    edges_(e, 0) = static_cast<int>(keys[e] >> 32);
    edges_(e, 1) = static_cast<int>(keys[e] & 0xffffffffu);
  }
}

void MeshTopology::orient_triangles() {
  const int T = triangle_count();
  std::vector<char> visited(T, 0);
  auto traverses_forward = [&](int t, int e) {
    const int k = side_of(triangle_edges_, t, e);
    return triangles_(t, k) == edges_(e, 0);
  };
  auto flip = [&](int t) {
    std::swap(triangles_(t, 1), triangles_(t, 2));
    std::swap(triangle_edges_(t, 0), triangle_edges_(t, 2));
    ++report_.reoriented_triangle_count;
  };
  for (int seed = 0; seed < T; ++seed) {
    if (visited[seed]) continue;
    visited[seed] = 1;
    std::queue<int> queue;
    queue.push(seed);
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop();
      for (int k = 0; k < 3; ++k) {
        const int e = triangle_edges_(t, k);
        if (edge_face_offsets_[e + 1] - edge_face_offsets_[e] != 2) continue;  // only manifold edges
        const int a = edge_faces_[edge_face_offsets_[e]];
        const int u = a == t ? edge_faces_[edge_face_offsets_[e] + 1] : a;
        if (visited[u]) continue;
        visited[u] = 1;
        if (traverses_forward(u, e) == traverses_forward(t, e)) flip(u);
        queue.push(u);
      }
    }
  }
}

void MeshTopology::classify_edges() {
  const int E = edge_count();
  edge_kinds_.assign(E, EdgeKind::Boundary);
  edge_triangles_.setConstant(E, 2, -1);
  interior_edges_.clear();
  for (int e = 0; e < E; ++e) {
    const int begin = edge_face_offsets_[e];
    const int count = edge_face_offsets_[e + 1] - begin;
    const int first = edge_faces_[begin];
    const int k = side_of(triangle_edges_, first, e);
    edges_(e, 0) = triangles_(first, k);  // direct the edge as its first triangle traverses it
    edges_(e, 1) = triangles_(first, (k + 1) % 3);
    edge_triangles_(e, 0) = first;
    if (count == 1) {
      ++report_.boundary_edge_count;
    } else if (count > 2) {
      edge_kinds_[e] = EdgeKind::NonManifold;
      ++report_.non_manifold_edge_count;
    } else {
      const int second = edge_faces_[begin + 1];
      const int j = side_of(triangle_edges_, second, e);
      if (triangles_(second, j) == edges_(e, 1)) {
        edge_kinds_[e] = EdgeKind::Interior;
        edge_triangles_(e, 1) = second;
        interior_edges_.push_back(e);
      } else {
        edge_kinds_[e] = EdgeKind::Seam;
        ++report_.seam_edge_count;
      }
    }
  }
  report_.edge_count = E;
}

void MeshTopology::find_pieces() {
  UnionFind sets(vertex_count_);
  std::vector<char> used(vertex_count_, 0);
  for (int t = 0; t < triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) used[triangles_(t, k)] = 1;
    sets.unite(triangles_(t, 0), triangles_(t, 1));
    sets.unite(triangles_(t, 0), triangles_(t, 2));
  }
  vertex_piece_.assign(vertex_count_, -1);
  std::vector<int> root_piece(vertex_count_, -1);
  int pieces = 0;
  for (int v = 0; v < vertex_count_; ++v) {
    if (!used[v]) {
      ++report_.loose_vertex_count;
      continue;
    }
    int& piece = root_piece[sets.find(v)];
    if (piece < 0) piece = pieces++;
    vertex_piece_[v] = piece;
  }
  report_.piece_count = pieces;
}

std::vector<std::vector<int>> piece_vertices(const MeshTopology& topology, std::vector<int>* loose) {
  std::vector<std::vector<int>> pieces(static_cast<std::size_t>(topology.report().piece_count));
  for (int v = 0; v < topology.vertex_count(); ++v) {
    const int piece = topology.vertex_piece()[v];
    if (piece >= 0) {
      pieces[static_cast<std::size_t>(piece)].push_back(v);
    } else if (loose != nullptr) {
      loose->push_back(v);
    }
  }
  return pieces;
}

}  // namespace shape_manifold
