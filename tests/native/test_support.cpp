#include "test_support.h"

#include "shape_manifold/mesh_io.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <utility>

namespace shape_manifold::test {
namespace {

Eigen::Vector3d point(const Points& positions, int v) { return positions.row(v).transpose(); }

TestMesh from_triangle_list(Points positions, const std::vector<std::array<int, 3>>& triangles) {
  TestMesh mesh;
  mesh.positions = std::move(positions);
  for (const auto& t : triangles) {
    mesh.corners.insert(mesh.corners.end(), t.begin(), t.end());
    mesh.sizes.push_back(3);
  }
  return mesh;
}

// Regular grid of nx x ny cells of size dx x dy in z = 0, as triangles or quads, counter-clockwise from +z.
TestMesh grid(int nx, int ny, double dx, double dy, bool quads) {
  TestMesh mesh;
  mesh.positions.resize((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) mesh.positions.row(j * (nx + 1) + i) << i * dx, j * dy, 0.0;
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int v00 = j * (nx + 1) + i, v10 = v00 + 1, v01 = v00 + nx + 1, v11 = v01 + 1;
      if (quads) {
        mesh.corners.insert(mesh.corners.end(), {v00, v10, v11, v01});
        mesh.sizes.push_back(4);
      } else {
        mesh.corners.insert(mesh.corners.end(), {v00, v10, v11, v00, v11, v01});
        mesh.sizes.insert(mesh.sizes.end(), {3, 3});
      }
    }
  }
  return mesh;
}

// Signed angle from u to w about `axis`, after projecting both onto the plane normal to the axis.
double signed_angle_about(const Eigen::Vector3d& u, const Eigen::Vector3d& w, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d p = u - u.dot(a) * a, q = w - w.dot(a) * a;
  return std::atan2(a.dot(p.cross(q)), p.dot(q));
}

Eigen::Vector3d ring_centroid(const Points& positions, int ring) {
  return positions.middleRows(4 * ring, 4).colwise().mean().transpose();
}

bool is_mesh_file(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".obj" || ext == ".off";
}

}  // namespace

MeshTopology TestMesh::topology() const { return MeshTopology::from_polygons(vertex_count(), corners, sizes); }

TestMesh icosphere(int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> vertices = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                           {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                           {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                           {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto found = midpoints.find(key);
      if (found != midpoints.end()) return found->second;
      vertices.push_back(0.5 * (vertices[a] + vertices[b]));
      return midpoints[key] = static_cast<int>(vertices.size()) - 1;
    };
    std::vector<std::array<int, 3>> refined;
    for (const auto& f : faces) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      refined.insert(refined.end(), {{f[0], ab, ca}, {f[1], bc, ab}, {f[2], ca, bc}, {ab, bc, ca}});
    }
    faces = std::move(refined);
  }
  Points positions(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t v = 0; v < vertices.size(); ++v) positions.row(v) = vertices[v].normalized().transpose();
  for (auto& f : faces) {  // wind outwards by construction rather than by trusting the table above
    const Eigen::Vector3d a = point(positions, f[0]), b = point(positions, f[1]), c = point(positions, f[2]);
    if ((b - a).cross(c - a).dot(a + b + c) < 0.0) std::swap(f[1], f[2]);
  }
  return from_triangle_list(std::move(positions), faces);
}

TestMesh open_grid(int nx, int ny) { return grid(nx, ny, 1.0, 1.0, false); }

TestMesh quad_grid(int nx, int ny) { return grid(nx, ny, 1.0, 1.0, true); }

TestMesh ngon_prism(int sides, int rings) {
  TestMesh mesh;
  mesh.positions.resize(sides * rings, 3);
  for (int k = 0; k < rings; ++k) {
    for (int i = 0; i < sides; ++i) {
      const double phi = 2.0 * M_PI * i / sides;
      mesh.positions.row(k * sides + i) << std::cos(phi), std::sin(phi), static_cast<double>(k);
    }
  }
  for (int k = 0; k + 1 < rings; ++k) {
    for (int i = 0; i < sides; ++i) {
      const int j = (i + 1) % sides;
      mesh.corners.insert(mesh.corners.end(), {k * sides + i, k * sides + j, (k + 1) * sides + j, (k + 1) * sides + i});
      mesh.sizes.push_back(4);
    }
  }
  for (int i = 0; i < sides; ++i) mesh.corners.push_back((rings - 1) * sides + i);  // top: counter-clockwise from +z
  for (int i = sides - 1; i >= 0; --i) mesh.corners.push_back(i);                   // bottom: from -z
  mesh.sizes.insert(mesh.sizes.end(), {sides, sides});
  return mesh;
}

TestMesh combined(const TestMesh& first, const TestMesh& second) {
  TestMesh mesh = first;
  mesh.positions.conservativeResize(first.vertex_count() + second.vertex_count(), 3);
  mesh.positions.bottomRows(second.vertex_count()) = second.positions;
  for (int v : second.corners) mesh.corners.push_back(v + first.vertex_count());
  mesh.sizes.insert(mesh.sizes.end(), second.sizes.begin(), second.sizes.end());
  return mesh;
}

TestMesh split_along(const TestMesh& mesh, int axis, double at, std::vector<int>* copied) {
  std::vector<char> above;
  std::vector<char> used_below(static_cast<std::size_t>(mesh.vertex_count()), 0);
  std::size_t offset = 0;
  for (int size : mesh.sizes) {
    double centroid = 0.0;
    for (int k = 0; k < size; ++k) centroid += mesh.positions(mesh.corners[offset + k], axis) / size;
    above.push_back(centroid > at);
    for (int k = 0; k < size && !above.back(); ++k) used_below[static_cast<std::size_t>(mesh.corners[offset + k])] = 1;
    offset += static_cast<std::size_t>(size);
  }
  TestMesh split = mesh;
  std::vector<int> copy_of(static_cast<std::size_t>(mesh.vertex_count()), -1), sources;
  offset = 0;
  for (std::size_t p = 0; p < mesh.sizes.size(); ++p) {
    for (int k = 0; k < mesh.sizes[p] && above[p]; ++k) {
      int& v = split.corners[offset + static_cast<std::size_t>(k)];
      if (!used_below[static_cast<std::size_t>(v)]) continue;
      int& copy = copy_of[static_cast<std::size_t>(v)];
      if (copy < 0) {
        copy = mesh.vertex_count() + static_cast<int>(sources.size());
        sources.push_back(v);
      }
      v = copy;
    }
    offset += static_cast<std::size_t>(mesh.sizes[p]);
  }
  split.positions = with_copies(mesh.positions, sources);
  if (copied) *copied = sources;
  return split;
}

Points with_copies(const Points& pose, const std::vector<int>& copied) {
  Points out(pose.rows() + static_cast<Eigen::Index>(copied.size()), 3);
  out.topRows(pose.rows()) = pose;
  for (std::size_t k = 0; k < copied.size(); ++k) out.row(pose.rows() + static_cast<Eigen::Index>(k)) = pose.row(copied[k]);
  return out;
}

TestMesh two_pieces() {
  TestMesh cloth = open_grid(3, 3);
  cloth.positions.col(0).array() += 5.0;  // well clear of the unit sphere
  return combined(icosphere(1), cloth);
}

TestMesh non_manifold_fin() {
  TestMesh mesh = open_grid(4, 4);
  // The diagonal of cell (1, 1) joins vertices (1, 1) and (2, 2); the fin stands up from it.
  const int a = 1 * 5 + 1, b = 2 * 5 + 2, fin = mesh.vertex_count();
  mesh.positions.conservativeResize(fin + 1, 3);
  mesh.positions.row(fin) << 1.5, 1.5, 0.8;
  mesh.corners.insert(mesh.corners.end(), {a, b, fin});
  mesh.sizes.push_back(3);
  return mesh;
}

TestMesh with_loose_vertex(TestMesh mesh, int index) {
  Points positions(mesh.vertex_count() + 1, 3);
  positions.topRows(index) = mesh.positions.topRows(index);
  positions.row(index) << 0.3, -0.2, 3.0;
  positions.bottomRows(mesh.vertex_count() - index) = mesh.positions.bottomRows(mesh.vertex_count() - index);
  mesh.positions = std::move(positions);
  for (int& v : mesh.corners) v += v >= index ? 1 : 0;
  return mesh;
}

TestMesh with_flipped_faces(TestMesh mesh, int every, int* reversed) {
  int count = 0;
  std::size_t offset = 0;
  for (std::size_t p = 0; p < mesh.sizes.size(); ++p) {
    if (p % every == static_cast<std::size_t>(every - 1)) {
      std::reverse(mesh.corners.begin() + offset, mesh.corners.begin() + offset + mesh.sizes[p]);
      ++count;
    }
    offset += mesh.sizes[p];
  }
  if (reversed) *reversed = count;
  return mesh;
}

Points wobbled(const Points& positions) {
  Points out = positions;
  for (Eigen::Index v = 0; v < positions.rows(); ++v) {
    const double x = positions(v, 0), y = positions(v, 1), z = positions(v, 2);
    out.row(v) += 0.15 * Eigen::RowVector3d(std::sin(1.3 * y + 0.4 * z + 0.2), std::sin(1.1 * z + 0.7 * x + 0.5),
                                            std::sin(0.9 * x + 1.2 * y + 0.1));
  }
  return out;
}

Bar box_bar(int segments, double length, double width) {
  Bar bar;
  bar.segments = segments;
  bar.length = length;
  Points positions(4 * (segments + 1), 3);
  const double h = 0.5 * width;
  const double corner[4][2] = {{h, -h}, {h, h}, {-h, h}, {-h, -h}};  // counter-clockwise from +z
  for (int k = 0; k <= segments; ++k) {
    for (int i = 0; i < 4; ++i) positions.row(4 * k + i) << corner[i][0], corner[i][1], length * k / segments;
  }
  std::vector<std::array<int, 3>> walls;
  for (int k = 0; k < segments; ++k) {
    for (int i = 0; i < 4; ++i) {
      const int a = 4 * k + i, b = 4 * k + (i + 1) % 4, c = b + 4, d = a + 4;
      walls.push_back({a, b, c});
      walls.push_back({a, c, d});
    }
  }
  bar.mesh = from_triangle_list(std::move(positions), walls);
  const int last = 4 * segments;
  bar.mesh.corners.insert(bar.mesh.corners.end(), {3, 2, 1, 0, last, last + 1, last + 2, last + 3});
  bar.mesh.sizes.insert(bar.mesh.sizes.end(), {4, 4});
  return bar;
}

Points twisted(const Bar& bar, double angle) {
  Points out = bar.mesh.positions;
  for (Eigen::Index v = 0; v < out.rows(); ++v) {
    const double phi = angle * out(v, 2) / bar.length;
    const double x = out(v, 0), y = out(v, 1);
    out(v, 0) = std::cos(phi) * x - std::sin(phi) * y;
    out(v, 1) = std::sin(phi) * x + std::cos(phi) * y;
  }
  return out;
}

double twist_angle(const Bar& bar, const Points& positions) {
  double total = 0.0;
  for (int k = 0; k < bar.segments; ++k) {
    const Eigen::Vector3d c0 = ring_centroid(positions, k), c1 = ring_centroid(positions, k + 1);
    total += signed_angle_about(point(positions, 4 * k) - c0, point(positions, 4 * (k + 1)) - c1, c1 - c0);
  }
  return total;
}

double ring_radius(const Bar& bar, const Points& positions, int ring) {
  if (ring < 0 || ring > bar.segments) throw std::out_of_range("no ring " + std::to_string(ring));
  const Eigen::Vector3d c = ring_centroid(positions, ring);
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) sum += (point(positions, 4 * ring + i) - c).norm();
  return sum / 4.0;
}

Strip flat_strip(int segments, int across) {
  Strip strip;
  strip.segments = segments;
  strip.across = across;
  strip.mesh = grid(segments, across, 1.0, 0.25, false);
  return strip;
}

Points curled(const Strip& strip, double angle) {
  Points out = strip.mesh.positions;
  const double turn = angle / (strip.segments - 1);  // one turn per inner ruling
  Eigen::Vector2d centre(0.0, 0.0);                  // (x, z) of the current column
  for (int i = 0; i <= strip.segments; ++i) {
    for (int j = 0; j <= strip.across; ++j) {
      const int v = j * (strip.segments + 1) + i;
      out(v, 0) = centre.x();
      out(v, 2) = centre.y();
    }
    centre += Eigen::Vector2d(std::cos(i * turn), std::sin(i * turn));
  }
  return out;
}

double curl_angle(const Strip& strip, const Points& positions) {
  const int row = strip.segments + 1;
  auto near_edge = [&](int i) { return point(positions, i); };
  // Width direction from the far edge to the near one, so that curled(strip, a) measures +a.
  auto width = [&](int i) -> Eigen::Vector3d { return near_edge(i) - point(positions, strip.across * row + i); };
  double total = 0.0;
  for (int i = 1; i < strip.segments; ++i) {
    total += signed_angle_about(near_edge(i) - near_edge(i - 1), near_edge(i + 1) - near_edge(i), width(i));
  }
  return total;
}

const std::vector<MeshFamily>& mesh_families() {
  static const std::vector<MeshFamily> families = [] {
    std::vector<MeshFamily> list = {
        {"closed", icosphere(2)},
        {"boundary", open_grid(6, 5)},
        {"quads", quad_grid(6, 5)},
        {"ngons", ngon_prism(7, 4)},
        {"two_pieces", two_pieces()},
        {"non_manifold_edge", non_manifold_fin()},
        {"loose_vertex", with_loose_vertex(icosphere(1), 20)},
        {"flipped_input", with_flipped_faces(icosphere(2), 3)},
    };
    for (auto& family : list) family.mesh.positions = wobbled(family.mesh.positions);
    return list;
  }();
  return families;
}

Eigen::Matrix3d random_rotation(std::mt19937& random) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(random), normal(random), normal(random), normal(random));
  return q.normalized().toRotationMatrix();
}

RigidMotion random_motion(std::mt19937& random, double reach) {
  std::uniform_real_distribution<double> offset(-reach, reach);
  RigidMotion motion;
  motion.rotation = random_rotation(random);
  motion.translation = Eigen::Vector3d(offset(random), offset(random), offset(random));
  return motion;
}

Points moved(const Points& positions, const RigidMotion& motion) {
  Points out(positions.rows(), 3);
  for (Eigen::Index v = 0; v < positions.rows(); ++v) {
    out.row(v) = (motion.rotation * positions.row(v).transpose() + motion.translation).transpose();
  }
  return out;
}

Points jittered(const Points& positions, double amount, std::mt19937& random) {
  std::uniform_real_distribution<double> offset(-amount, amount);
  Points out = positions;
  for (Eigen::Index i = 0; i < out.size(); ++i) out.data()[i] += offset(random);
  return out;
}

double max_vertex_distance(const Points& a, const Points& b) { return (a - b).rowwise().norm().maxCoeff(); }

double mean_edge_length(const MeshTopology& topology, const Points& positions) {
  double sum = 0.0;
  for (int e = 0; e < topology.edge_count(); ++e) {
    sum += (positions.row(topology.edges()(e, 1)) - positions.row(topology.edges()(e, 0))).norm();
  }
  return sum / topology.edge_count();
}

double triangle_area(const MeshTopology& topology, const Points& positions, int t) {
  const auto& triangles = topology.triangles();
  const Eigen::Vector3d a = positions.row(triangles(t, 0)), b = positions.row(triangles(t, 1)),
                        c = positions.row(triangles(t, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

RowMatrix stack_poses(const std::vector<Points>& poses) {
  RowMatrix stack(static_cast<Eigen::Index>(poses.size()), poses.front().size());
  for (std::size_t j = 0; j < poses.size(); ++j) {
    stack.row(j) = Eigen::Map<const Eigen::RowVectorXd>(poses[j].data(), poses[j].size());
  }
  return stack;
}

Points unstack_pose(const RowMatrix& stack, Eigen::Index row) {
  return Eigen::Map<const Points>(stack.row(row).data(), stack.cols() / 3, 3);
}

std::string datasets_root() { return SHAPE_MANIFOLD_DATASETS; }

bool dataset_available(const std::string& folder) {
  return std::filesystem::is_directory(std::filesystem::path(datasets_root()) / folder);
}

MeshTopology PoseSet::topology() const {
  return MeshTopology::from_polygons(static_cast<int>(poses.front().rows()), corners, sizes);
}

PoseSet load_pose_set(const std::string& folder, std::size_t max_poses) {
  PoseSet set;
  set.folder = folder;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(datasets_root()) / folder)) {
    if (entry.is_regular_file() && is_mesh_file(entry.path())) set.files.push_back(entry.path().string());
  }
  std::sort(set.files.begin(), set.files.end());
  if (set.files.size() > max_poses) set.files.resize(max_poses);
  if (set.files.empty()) throw std::runtime_error(folder + " holds no mesh files");
  for (const std::string& file : set.files) {
    PolygonMesh mesh = read_mesh(file);
    if (set.poses.empty()) {
      set.corners = std::move(mesh.corner_vertices);
      set.sizes = std::move(mesh.polygon_sizes);
    } else if (mesh.corner_vertices != set.corners || mesh.polygon_sizes != set.sizes ||
               mesh.positions.rows() != set.poses.front().rows()) {
      throw std::runtime_error(file + " does not share the face list of " + set.files.front());
    }
    set.poses.push_back(std::move(mesh.positions));
  }
  return set;
}

namespace {

Points bent_near(const Points& rest, const Eigen::RowVector3d& centre, double radius, double amount) {
  Points moved = rest;
  for (Eigen::Index v = 0; v < rest.rows(); ++v) {
    const double r = (rest.row(v) - centre).norm() / radius;
    if (r >= 1.0) continue;
    const double falloff = 1.0 - 0.5 * r * r;  // at least 1/2 inside: every moved vertex moves clearly
    moved(v, 0) += amount * falloff * rest(v, 1);
    moved(v, 2) += amount * falloff * (0.5 + rest(v, 0) - centre.x());
  }
  return moved;
}

// The vertex of piece 0 nearest to `corner`.
Eigen::RowVector3d nearest_in_piece(const MeshTopology& topology, const Points& rest, const Eigen::RowVector3d& corner) {
  int best = -1;
  for (int v = 0; v < topology.vertex_count(); ++v) {
    if (topology.vertex_piece()[v] == 0 && (best < 0 || (rest.row(v) - corner).norm() < (rest.row(best) - corner).norm())) best = v;
  }
  return rest.row(best);
}

}  // namespace

LocalKeys local_keys(const TestMesh& mesh) {
  const Points& rest = mesh.positions;
  const MeshTopology topology = mesh.topology();
  Eigen::RowVector3d low = Eigen::RowVector3d::Constant(1e300), high = -low;
  for (int v = 0; v < topology.vertex_count(); ++v) {
    if (topology.vertex_piece()[v] == 0) low = low.cwiseMin(rest.row(v)), high = high.cwiseMax(rest.row(v));
  }
  const double radius = 0.25 * (high - low).norm(), amount = 0.3 * mean_edge_length(topology, rest);
  const Points first = bent_near(rest, nearest_in_piece(topology, rest, low), radius, amount);
  const Points second = bent_near(rest, nearest_in_piece(topology, rest, high), radius, -amount);
  LocalKeys keys{topology, stack_poses({rest, first, second, first + second - rest}), {}};
  const int V = keys.topology.vertex_count();
  std::vector<char> still(V);
  for (int v = 0; v < V; ++v) {
    still[v] = keys.topology.vertex_piece()[v] >= 0 && first.row(v) == rest.row(v) && second.row(v) == rest.row(v);
  }
  keys.untouched = still;
  for (int e = 0; e < keys.topology.edge_count(); ++e) {
    const int a = keys.topology.edges()(e, 0), b = keys.topology.edges()(e, 1);
    if (!still[a] || !still[b]) keys.untouched[a] = keys.untouched[b] = 0;
  }
  return keys;
}

LocalKeys piece_keys(const TestMesh& mesh) {
  LocalKeys keys = local_keys(mesh);
  const Points rest = unstack_pose(keys.keyframes, 0), first = unstack_pose(keys.keyframes, 1);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  Points second = rest;
  const std::vector<std::vector<int>> pieces = piece_vertices(keys.topology);
  for (std::size_t p = 1; p < pieces.size(); ++p) {
    Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
    for (int v : pieces[p]) centroid += rest.row(v);
    centroid /= static_cast<double>(pieces[p].size());
    const Eigen::RowVector3d shift(0.4, -0.2, 0.3);
    for (int v : pieces[p]) second.row(v) = (rest.row(v) - centroid) * turn.transpose() + centroid + shift;
  }
  keys.keyframes = stack_poses({rest, first, second, first + second - rest});
  keys.untouched.clear();
  return keys;
}

}  // namespace shape_manifold::test
