#include "benchmark_meshes.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace shape_manifold::benchmarks {

PoseSet read_pose_set(const std::string& name, const std::string& folder) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".obj" || ext == ".off" || ext == ".ply") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::invalid_argument(folder + ": no pose files");
  PoseSet set;
  set.name = name;
  set.files = files;
  for (std::size_t j = 0; j < files.size(); ++j) {
    PolygonMesh mesh = read_mesh(files[j]);
    if (j == 0) {
      set.corner_vertices = mesh.corner_vertices;
      set.polygon_sizes = mesh.polygon_sizes;
      set.poses.resize(static_cast<Eigen::Index>(files.size()), mesh.positions.size());
    } else if (mesh.positions.size() != set.poses.cols()) {
      throw std::invalid_argument(files[j] + ": vertex count differs from the first pose");
    }
    set.poses.row(static_cast<Eigen::Index>(j)) = Eigen::Map<const Eigen::RowVectorXd>(mesh.positions.data(), mesh.positions.size());
  }
  return set;
}

PoseSet refine_midpoints(const PoseSet& set) {
  const int V = set.vertex_count();
  std::map<std::uint64_t, int> midpoint;
  std::vector<std::array<int, 2>> ends;
  auto vertex_between = [&](int a, int b) {
    const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint64_t>(std::max(a, b));
    auto [it, added] = midpoint.emplace(key, V + static_cast<int>(ends.size()));
    if (added) ends.push_back({a, b});
    return it->second;
  };
  PoseSet refined;
  refined.name = set.name + "-refined";
  for (std::size_t f = 0; f < set.polygon_sizes.size(); ++f) {
    if (set.polygon_sizes[f] != 3) throw std::invalid_argument("refine_midpoints needs a triangle mesh");
    const int* c = set.corner_vertices.data() + 3 * f;
    const int ab = vertex_between(c[0], c[1]), bc = vertex_between(c[1], c[2]), ca = vertex_between(c[2], c[0]);
    for (const auto& tri : {std::array<int, 3>{c[0], ab, ca}, {ab, c[1], bc}, {ca, bc, c[2]}, {ab, bc, ca}}) {
      refined.corner_vertices.insert(refined.corner_vertices.end(), tri.begin(), tri.end());
      refined.polygon_sizes.push_back(3);
    }
  }
  const int refined_count = V + static_cast<int>(ends.size());
  refined.poses.resize(set.poses.rows(), 3 * static_cast<Eigen::Index>(refined_count));
  refined.poses.leftCols(3 * static_cast<Eigen::Index>(V)) = set.poses;
  for (std::size_t m = 0; m < ends.size(); ++m) {
    const Eigen::Index out = 3 * (V + static_cast<Eigen::Index>(m));
    refined.poses.middleCols<3>(out) = 0.5 * (set.poses.middleCols<3>(3 * ends[m][0]) + set.poses.middleCols<3>(3 * ends[m][1]));
  }
  return refined;
}

PoseSet add_cards(const PoseSet& set, int count) {
  const int V = set.vertex_count();
  const Eigen::Map<const Points> first(set.poses.row(0).data(), V, 3);
  const double side = (first.colwise().maxCoeff() - first.colwise().minCoeff()).norm() / 200.0;
  const Eigen::Matrix<double, 4, 3> square = side * (Eigen::Matrix<double, 4, 3>() << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0).finished();
  PoseSet carded = set;
  carded.name = set.name + "-cards";
  carded.poses.resize(set.poses.rows(), 3 * (static_cast<Eigen::Index>(V) + 4 * count));
  carded.poses.leftCols(3 * static_cast<Eigen::Index>(V)) = set.poses;
  for (int card = 0; card < count; ++card) {
    const int carrier = static_cast<int>(static_cast<long>(card) * V / count);
    const int base = V + 4 * card;
    for (int corner = 0; corner < 4; ++corner) carded.corner_vertices.push_back(base + corner);
    carded.polygon_sizes.push_back(4);
    for (Eigen::Index pose = 0; pose < set.poses.rows(); ++pose) {
      for (int corner = 0; corner < 4; ++corner) {
        carded.poses.row(pose).segment<3>(3 * (base + corner)) = set.poses.row(pose).segment<3>(3 * carrier) + square.row(corner);
      }
    }
  }
  return carded;
}

std::string flag_value(int argc, char** argv, int& i) {
  if (i + 1 >= argc) throw std::invalid_argument(std::string(argv[i]) + " needs a value");
  return argv[++i];
}

long flag_number(int argc, char** argv, int& i) { return std::atol(flag_value(argc, argv, i).c_str()); }

}  // namespace shape_manifold::benchmarks
