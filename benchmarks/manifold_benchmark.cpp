// Speed of the shape manifold (paper sections 3-4) on a real pose set, printed as a table:
//
//   manifold_benchmark FOLDER [--frames N] [--queries N] [--cards N]
//
// --cards N adds N separate small quads that follow the set's vertices (hair cards, eyelashes): many
// pieces of a few vertices each, which a rig carries beside its main mesh.
// build: features, layout, Delaunay control mesh, Loop surface and domain from the set's poses;
// weights: one domain point to keyframe weights (what the live preview does per cursor move);
// sequence: N frames along a closed path through every keyframe, sampled end to end on all cores.

#include "benchmark_meshes.h"

#include "shape_manifold/bspline_path.h"
#include "shape_manifold/shape_manifold.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using namespace shape_manifold;

namespace {

double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

}  // namespace

int main(int argc, char** argv) try {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // lines appear as measured, also when piped to a file
  std::string folder;
  int frames = 120, queries = 20000, cards = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--frames" || flag == "--queries") {
      (flag == "--frames" ? frames : queries) = std::max<int>(1, benchmarks::flag_number(argc, argv, i));
    } else if (flag == "--cards") {
      cards = std::max<int>(0, benchmarks::flag_number(argc, argv, i));
    } else {
      folder = flag;
    }
  }
  if (folder.empty()) throw std::invalid_argument("usage: manifold_benchmark FOLDER [--frames N] [--queries N] [--cards N]");
  benchmarks::PoseSet set = benchmarks::read_pose_set(folder, folder);
  if (cards > 0) set = benchmarks::add_cards(set, cards);
  const MeshTopology topology = MeshTopology::from_polygons(set.vertex_count(), set.corner_vertices, set.polygon_sizes);
  std::printf("%s: %d keyframes, %d vertices, %d pieces\n", folder.c_str(), static_cast<int>(set.poses.rows()),
              set.vertex_count(), topology.report().piece_count);

  std::vector<double> builds;
  for (int k = 0; k < 5; ++k) {
    const auto start = std::chrono::steady_clock::now();
    const ShapeManifold manifold(topology, set.poses);
    builds.push_back(milliseconds_since(start));
  }
  std::printf("  build (features, layout, Delaunay, Loop surface, domain; reconstruction setup) median %.1f ms\n",
              median(builds));

  ShapeManifoldOptions options;
  options.reconstruction.mode = ReconstructionMode::Fast;
  ShapeManifold manifold(topology, set.poses, options);
  const Points2& keyframe_points = manifold.keyframe_points();
  const Eigen::Vector2d low = keyframe_points.colwise().minCoeff().transpose();
  const Eigen::Vector2d high = keyframe_points.colwise().maxCoeff().transpose();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector2d> points(queries);
  for (auto& p : points) p = low + (high - low).cwiseProduct(Eigen::Vector2d(unit(random), unit(random)));
  double checksum = 0.0;
  auto start = std::chrono::steady_clock::now();
  for (const auto& p : points) checksum += manifold.weights_at(p)[0];
  const double per_query_us = 1000.0 * milliseconds_since(start) / queries;
  std::printf("  weights for one domain point: %.1f microseconds (%d random points in the layout's box; checksum %.3g)\n",
              per_query_us, queries, checksum);

  std::vector<double> previews;
  for (int k = 0; k < 20; ++k) {
    start = std::chrono::steady_clock::now();
    manifold.preview(points[k]);
    previews.push_back(milliseconds_since(start));
  }
  std::printf("  preview (weights + fast reconstruction) median %.1f ms\n", median(previews));

  const InterpolatingSpline path(keyframe_points, true);
  const Points2 samples = path.sample(frames, PathSpacing::ArcLength);
  start = std::chrono::steady_clock::now();
  const SequenceResult sequence = manifold.sample(samples);
  const double sequence_ms = milliseconds_since(start);
  std::printf("  %d frames along a closed path through every keyframe, fast mode, all cores: %.0f ms (%.1f ms per frame)\n",
              frames, sequence_ms, sequence_ms / frames);
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "manifold_benchmark: %s\n", error.what());
  return 1;
}
