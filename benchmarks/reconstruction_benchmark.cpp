// Speed and fidelity of features -> mesh reconstruction on a real pose set, printed as a table.
//
//   reconstruction_benchmark FOLDER [--refine N] [--frames N] [--accurate-frames N] [--accurate-bake]
//
// FOLDER holds the poses of one character (../shared/datasets/<set>); --refine splits every triangle
// into four N times (one shared topology) for larger meshes. The sequence blends the features of the
// first two poses over --frames frames, each placed on the vertex-space blend: the situation of a bake.
// Run one set per process so that the peak memory printed belongs to that set. "Frame by frame" is
// the live preview (one frame at a time; its sparse factorisations use both cores when free),
// "frames on all cores" a bake (frames side by side; a factorisation takes a second core only while
// no other is running). --accurate-bake also reconstructs the whole sequence in accurate mode on all
// cores, each worker warm-starting along its frames, as a bake does.

#include "benchmark_meshes.h"

#include "shape_manifold/mesh_reconstruction.h"
#include "shape_manifold/rigid_alignment.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

using namespace shape_manifold;

namespace {

struct Arguments {
  std::string folder;
  int refine = 0;
  int frames = 30;
  int accurate_frames = 3;
  bool accurate_bake = false;
};

Arguments parse(int argc, char** argv) {
  Arguments args;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--refine") args.refine = static_cast<int>(benchmarks::flag_number(argc, argv, i));
    else if (flag == "--frames") args.frames = std::max(2, static_cast<int>(benchmarks::flag_number(argc, argv, i)));
    else if (flag == "--accurate-frames") args.accurate_frames = std::max(0, static_cast<int>(benchmarks::flag_number(argc, argv, i)));
    else if (flag == "--accurate-bake") args.accurate_bake = true;
    else args.folder = flag;
  }
  if (args.folder.empty()) {
    throw std::invalid_argument(
        "usage: reconstruction_benchmark FOLDER [--refine N] [--frames N] [--accurate-frames N] [--accurate-bake]");
  }
  return args;
}

double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

double peak_memory_megabytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  }
  return 0.0;
}

// Height over longest side of the thinnest triangle: how close a result comes to a flat triangle,
// where the dihedral angles of its edges jump by pi.
double thinnest_triangle(const MeshTopology& topology, const Points& positions) {
  double thinnest = std::numeric_limits<double>::infinity();
  for (int t = 0; t < topology.triangle_count(); ++t) {
    const Eigen::Vector3d a = positions.row(topology.triangles()(t, 0)), b = positions.row(topology.triangles()(t, 1)),
                          c = positions.row(topology.triangles()(t, 2));
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    if (longest > 0.0) thinnest = std::min(thinnest, (b - a).cross(c - a).norm() / (longest * longest));
  }
  return thinnest;
}

Eigen::Map<const Points> pose(const RowMatrix& poses, Eigen::Index j, int vertex_count) {
  return Eigen::Map<const Points>(poses.row(j).data(), vertex_count, 3);
}

}  // namespace

int main(int argc, char** argv) try {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // lines appear as measured, also when piped to a file
  const Arguments args = parse(argc, argv);
  std::string name = args.folder.substr(args.folder.find_last_of('/', args.folder.size() - 2) + 1);
  if (!name.empty() && name.back() == '/') name.pop_back();
  benchmarks::PoseSet set = benchmarks::read_pose_set(name, args.folder);
  for (int r = 0; r < args.refine; ++r) set = benchmarks::refine_midpoints(set);
  const int V = set.vertex_count();
  const MeshTopology topology = MeshTopology::from_polygons(V, set.corner_vertices, set.polygon_sizes);
  const RowMatrix keyframes = pose_features(topology, set.poses.topRows(2));
  const double diagonal = bounding_box_diagonal(pose(set.poses, 0, V));
  std::printf("set %s%s: %d vertices, %d triangles, %d poses\n", name.c_str(),
              args.refine ? (" refined x" + std::to_string(args.refine)).c_str() : "", V,
              topology.triangle_count(), static_cast<int>(set.poses.rows()));

  auto start = std::chrono::steady_clock::now();
  Reconstructor fast(topology);
  std::printf("  setup (connectivity analysis and factorisations)  %9.1f ms\n", milliseconds_since(start));

  double worst_pose_error = 0.0;
  const RowMatrix all_features = pose_features(topology, set.poses);
  for (Eigen::Index j = 0; j < set.poses.rows(); ++j) {
    const ReconstructionResult result = fast.reconstruct(all_features.row(j).transpose(), pose(set.poses, j, V));
    worst_pose_error = std::max(worst_pose_error, max_distance_after_alignment(result.positions, pose(set.poses, j, V)) / diagonal);
  }
  std::printf("  poses reproduced: max vertex error / bbox diagonal  %9.2e\n", worst_pose_error);

  // The sequence: features and vertex-space references blended from pose 0 to pose 1.
  RowMatrix features(args.frames, keyframes.cols()), references(args.frames, set.poses.cols());
  for (int f = 0; f < args.frames; ++f) {
    const double w = static_cast<double>(f) / (args.frames - 1);
    features.row(f) = (1 - w) * keyframes.row(0) + w * keyframes.row(1);
    references.row(f) = (1 - w) * set.poses.row(0) + w * set.poses.row(1);
  }
  std::vector<double> times, energies_fast;
  std::vector<Points> fast_frames;
  int repaired = 0;
  for (int f = 0; f < args.frames; ++f) {
    start = std::chrono::steady_clock::now();
    ReconstructionResult result = fast.reconstruct(features.row(f).transpose(), pose(references, f, V));
    times.push_back(milliseconds_since(start));
    energies_fast.push_back(result.report.energy);
    repaired = std::max(repaired, result.report.repaired_triangles);
    fast_frames.push_back(std::move(result.positions));
  }
  std::printf("  fast, frame by frame: median %.1f ms, max %.1f ms per frame (%d frames; repaired triangles <= %d)\n",
              median(times), *std::max_element(times.begin(), times.end()), args.frames, repaired);
  start = std::chrono::steady_clock::now();
  const SequenceResult parallel = reconstruct_sequence(fast, features, references);
  const double parallel_ms = milliseconds_since(start);
  std::printf("  fast, frames on all cores: %d frames in %.0f ms = %.1f ms per frame\n", args.frames, parallel_ms, parallel_ms / args.frames);

  if (args.accurate_frames > 0) {
    ReconstructionOptions options;
    options.mode = ReconstructionMode::Accurate;
    Reconstructor accurate(topology, options);
    std::vector<double> accurate_times, distances, energy_ratio;
    int iterations = 0, unconverged = 0;
    for (int k = 0; k < args.accurate_frames; ++k) {
      const int f = (k + 1) * (args.frames - 1) / (args.accurate_frames + 1);
      start = std::chrono::steady_clock::now();
      const ReconstructionResult result = accurate.reconstruct(features.row(f).transpose(), pose(references, f, V), false);
      accurate_times.push_back(milliseconds_since(start));
      iterations = std::max(iterations, result.report.shell_iterations);
      unconverged += result.report.converged ? 0 : 1;
      distances.push_back(max_distance_after_alignment(fast_frames[f], result.positions) / diagonal);
      std::printf("  frame %2d: shell energy fast %.4g, accurate %.4g; fast-accurate max vertex distance / diagonal %.3g; "
                  "thinnest triangle (height / longest side) fast %.2g, accurate %.2g\n",
                  f, energies_fast[f], result.report.energy, distances.back(), thinnest_triangle(topology, fast_frames[f]),
                  thinnest_triangle(topology, result.positions));
    }
    std::printf("  accurate, frame by frame: median %.0f ms per frame, <= %d Levenberg-Marquardt iterations, %d of %d not converged\n",
                median(accurate_times), iterations, unconverged, args.accurate_frames);
  }
  if (args.accurate_bake) {
    ReconstructionOptions options;
    options.mode = ReconstructionMode::Accurate;
    const Reconstructor accurate(topology, options);
    start = std::chrono::steady_clock::now();
    const SequenceResult bake = reconstruct_sequence(accurate, features, references);
    const double bake_ms = milliseconds_since(start);
    int iterations = 0, unconverged = 0;
    for (const ReconstructionReport& report : bake.reports) {
      iterations = std::max(iterations, report.shell_iterations);
      unconverged += report.converged ? 0 : 1;
    }
    std::printf("  accurate, frames on all cores: %d frames in %.1f s = %.0f ms per frame, <= %d iterations, %d not converged\n",
                args.frames, bake_ms / 1000, bake_ms / args.frames, iterations, unconverged);
  }
  std::printf("  peak memory (VmHWM) %.0f MB\n", peak_memory_megabytes());
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "reconstruction_benchmark: %s\n", error.what());
  return 1;
}
