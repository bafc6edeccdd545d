// Evenness and edge lengths of two-pose sweeps over every consecutive pair of a pose set.
//
//   sweep_benchmark FOLDER... [--frames N] [--pairs I-J,...] [--steps] [--accurate [--anchor-weight W]]
//                   [--cold] [--decimate V] [--sequence]
//
// Each FOLDER holds the poses of one character (../shared/datasets/<set>), read in file-name order;
// --decimate collapses edges of the first pose down to about V vertices and moves the survivors with
// every pose (decimate_pose_set), a low-poly version of the same motion.
// Their features are taken together (pose_features: angles unwrapped across the whole set, as a
// manifold or a piecewise blend of the set uses them). For every consecutive pair (i, i + 1), or the
// pairs --pairs names, N frames (default 65) of t in [0, 1] blend the pair's features linearly and are
// reconstructed in fast mode (--accurate: accurate mode, each frame warm-starting from the one before as
// a bake does, or with --cold from its own fast result, with ReconstructionOptions.anchor_weight W,
// default the library's) and placed as the
// manifold places its frames: solved against the
// vertex-space blend (1 - t) X_i + t X_{i+1}, then turned by the mean of its fits onto X_i and X_{i+1}
// (place_on_keyframes).
// --sequence sweeps the keys in order instead, as Through Keyframes bakes them: a ShapeManifold over the
// set, sampled along a KeyframeSequence (sample_sequence(): C2, each step blending the pair and its
// neighbours in the order, negative weights included), N - 1 steps per pair; lendev is then against the linear blend of the
// pair's lengths, as before, although the C2 curve itself leaves it. "vb ratio" is then the ratio of
// the keys blended in vertex space along the same sequence (the reference the frames are placed on), the
// evenness the curve itself allows: ours above it is unevenness of our own.
// Printed per pair:
//   ratio   the largest per-frame step over the median step, where the step of frame k is the largest
//           vertex displacement between frames k and k + 1 (max over vertices of |x_{k+1} - x_k|);
//           1 means even motion, a pop shows as a large ratio
//   at t    where the largest step starts, and the vertex that moves most there
//   spike   the largest step over the smaller of its two neighbours: near 1 where the speed changes
//           smoothly, however much (a part swinging faster through the middle of a pair), large at a
//           frame or two that jump out of the motion
//   shape   the same ratio for the change of shape alone: the step of frame k is then the largest
//           vertex distance between frames k and k + 1 after the best rigid fit of one onto the other,
//           which leaves out the rigid placement
//   lendev  the mean over frames and edges of |l - l_lin| / l_lin, l_lin the linear blend of the two
//           poses' lengths: for our frames and for the vertex-space blend (Blender's linear blend)
//   rings   the vertex rings that the two poses' features close differently (core/ring_holonomy.h):
//           every blend of the two passes a half turn at each of them, where its lengths and angles
//           describe no ring (a pop can follow from a few of them, or none from many)
// and per set the worst ratio and the mean of each lendev over its pairs. --steps also prints every
// pair's steps over the median step, frame by frame.

#include "benchmark_meshes.h"
#include "pose_set_decimation.h"

#include "shape_manifold/keyframe_sequence.h"
#include "shape_manifold/mesh_reconstruction.h"
#include "shape_manifold/rigid_alignment.h"
#include "shape_manifold/shape_manifold.h"

#include "core/ring_holonomy.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

using namespace shape_manifold;

namespace {

struct Arguments {
  std::vector<std::string> folders;
  int frames = 65;
  std::vector<std::pair<int, int>> pairs;  // empty: every consecutive pair
  bool steps = false;                       // print the steps of every sweep
  int decimate = 0;                          // vertices of the decimated sets; 0: as read
  bool warm_start = true;                    // accurate mode: start each frame from the one before
  bool sequence = false;                     // the keys in order through a manifold, not two-pose blends
  ReconstructionOptions options;            // fast mode unless --accurate
};

std::vector<std::pair<int, int>> parse_pairs(const std::string& text) {
  std::vector<std::pair<int, int>> pairs;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    const std::size_t dash = item.find('-');
    if (dash == std::string::npos) throw std::invalid_argument("--pairs wants I-J[,I-J...], got " + text);
    pairs.emplace_back(std::atoi(item.substr(0, dash).c_str()), std::atoi(item.substr(dash + 1).c_str()));
    start = end + 1;
  }
  return pairs;
}

Arguments parse(int argc, char** argv) {
  Arguments args;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--frames") args.frames = std::max(3, static_cast<int>(benchmarks::flag_number(argc, argv, i)));
    else if (flag == "--pairs") args.pairs = parse_pairs(benchmarks::flag_value(argc, argv, i));
    else if (flag == "--steps") args.steps = true;
    else if (flag == "--accurate") args.options.mode = ReconstructionMode::Accurate;
    else if (flag == "--cold") args.warm_start = false;
    else if (flag == "--sequence") args.sequence = true;
    else if (flag == "--decimate") args.decimate = static_cast<int>(benchmarks::flag_number(argc, argv, i));
    else if (flag == "--anchor-weight") args.options.anchor_weight = std::stod(benchmarks::flag_value(argc, argv, i));
    else args.folders.push_back(flag);
  }
  if (args.folders.empty()) {
    throw std::invalid_argument(
        "usage: sweep_benchmark FOLDER... [--frames N] [--pairs I-J,...] [--steps] [--accurate [--anchor-weight W]] "
        "[--cold] [--decimate V] [--sequence]");
  }
  return args;
}

std::string folder_name(std::string folder) {
  while (folder.size() > 1 && folder.back() == '/') folder.pop_back();
  return folder.substr(folder.find_last_of('/') + 1);
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

// Mean over edges of |l - l_lin| / l_lin for positions x.
double mean_length_deviation(const MeshTopology& topology, const Points& x, const Eigen::VectorXd& linear) {
  const auto& edges = topology.edges();
  double sum = 0.0;
  for (int e = 0; e < topology.edge_count(); ++e) {
    const double l = (x.row(edges(e, 1)) - x.row(edges(e, 0))).norm();
    sum += std::abs(l - linear[e]) / linear[e];
  }
  return sum / topology.edge_count();
}

struct PairFigures {
  double ratio = 0.0, shape_ratio = 0.0, spike = 1.0;
  double t_at_largest = 0.0;
  int vertex_at_largest = -1;
  double lendev_ours = 0.0, lendev_linear = 0.0;
  std::vector<double> steps;  // over the median step
};

// The placed frames of the two-pose sweep i -> j: features blended linearly, solved against the vertex
// blend, turned by the mean of the fits onto X_i and X_j.
std::vector<Points> pair_frames(const MeshTopology& topology, Reconstructor& reconstructor, const RowMatrix& features,
                                const RowMatrix& poses, int i, int j, int frames, bool warm_start) {
  const int V = topology.vertex_count();
  const Eigen::Map<const Points> a(poses.row(i).data(), V, 3), b(poses.row(j).data(), V, 3);
  reconstructor.reset_warm_start();  // each sweep is a bake of its own
  std::vector<Points> result;
  for (int f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / (frames - 1);
    const Eigen::VectorXd blend = ((1 - t) * features.row(i) + t * features.row(j)).transpose();
    const Points reference = (1 - t) * a + t * b;
    Points x = reconstructor.reconstruct(blend, reference, warm_start).positions;
    Eigen::VectorXd weights = Eigen::VectorXd::Zero(poses.rows());
    weights[i] += 1.0 - t;
    weights[j] += t;
    place_on_keyframes(topology, x, poses, weights, Eigen::VectorXd());
    result.push_back(std::move(x));
  }
  return result;
}

// `frames` even parameters through step `segment` of a sequence.
std::vector<double> segment_parameters(int segment, int frames) {
  std::vector<double> parameters;
  for (int f = 0; f < frames; ++f) parameters.push_back(segment + static_cast<double>(f) / (frames - 1));
  return parameters;
}

// The frames of step `segment` of the keys in file order, sampled as a bake does (sample_sequence).
std::vector<Points> sequence_frames(const ShapeManifold& manifold, const KeyframeSequence& sequence, int segment, int frames) {
  const SequenceResult sampled = manifold.sample_sequence(sequence, segment_parameters(segment, frames));
  std::vector<Points> result;
  for (int f = 0; f < frames; ++f) result.push_back(Eigen::Map<const Points>(sampled.positions.row(f).data(), manifold.topology().vertex_count(), 3));
  return result;
}

// The poses blended in vertex space along step `segment` as sample_sequence() blends its reference.
std::vector<Points> vertex_blend_frames(const RowMatrix& poses, const KeyframeSequence& sequence, int segment, int frames) {
  const RowMatrix blended = sequence.blend(segment_parameters(segment, frames), poses, 3);
  const int V = static_cast<int>(poses.cols() / 3);
  std::vector<Points> result;
  for (int f = 0; f < frames; ++f) result.push_back(Eigen::Map<const Points>(blended.row(f).data(), V, 3));
  return result;
}

// Evenness and lengths of a pair's frames (t = f / (frames - 1) from pose i to pose j).
PairFigures measure(const MeshTopology& topology, const std::vector<Points>& frames, const RowMatrix& features,
                    const RowMatrix& poses, int i, int j) {
  const int V = topology.vertex_count(), E = topology.edge_count();
  const int count = static_cast<int>(frames.size());
  const Eigen::Map<const Points> a(poses.row(i).data(), V, 3), b(poses.row(j).data(), V, 3);
  PairFigures figures;
  std::vector<double> steps, shape_steps;
  double largest = -1.0;
  for (int f = 0; f < count; ++f) {
    const double t = static_cast<double>(f) / (count - 1);
    const Eigen::VectorXd linear = ((1 - t) * features.row(i).tail(E) + t * features.row(j).tail(E)).transpose();
    figures.lendev_ours += mean_length_deviation(topology, frames[f], linear) / count;
    figures.lendev_linear += mean_length_deviation(topology, (1 - t) * a + t * b, linear) / count;
    if (f == 0) continue;
    Eigen::Index vertex = 0;
    steps.push_back((frames[f] - frames[f - 1]).rowwise().norm().maxCoeff(&vertex));
    shape_steps.push_back(max_distance_after_alignment(frames[f], frames[f - 1]));
    if (steps.back() > largest) {
      largest = steps.back();
      figures.t_at_largest = static_cast<double>(f - 1) / (count - 1);
      figures.vertex_at_largest = static_cast<int>(vertex);
    }
  }
  const double typical = median(steps), typical_shape = median(shape_steps);
  figures.ratio = typical > 0.0 ? largest / typical : 1.0;
  const double largest_shape = *std::max_element(shape_steps.begin(), shape_steps.end());
  figures.shape_ratio = typical_shape > 0.0 ? largest_shape / typical_shape : 1.0;
  for (size_t k = 1; k + 1 < steps.size(); ++k) {
    const double neighbour = std::min(steps[k - 1], steps[k + 1]);
    if (neighbour > 0.0) figures.spike = std::max(figures.spike, steps[k] / neighbour);
  }
  for (double step : steps) figures.steps.push_back(typical > 0.0 ? step / typical : 1.0);
  return figures;
}

// The vertex rings whose walks (core/ring_holonomy.h) poses i and j close to different signs, counted
// where both walks close.
int rings_closed_differently(const detail::VertexRings& rings, const RowMatrix& features, int i, int j) {
  const Eigen::VectorXd a = detail::ring_walk_w(rings, features.row(i).transpose());
  const Eigen::VectorXd b = detail::ring_walk_w(rings, features.row(j).transpose());
  int count = 0;
  for (int k = 0; k < rings.count(); ++k) {
    const bool closed = std::abs(a[k]) >= detail::kClosedRingWalk && std::abs(b[k]) >= detail::kClosedRingWalk;
    count += closed && (a[k] > 0.0) != (b[k] > 0.0);
  }
  return count;
}

}  // namespace

int main(int argc, char** argv) try {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // lines appear as measured, also when piped to a file
  const Arguments args = parse(argc, argv);
  if (args.options.mode == ReconstructionMode::Accurate) {
    std::printf("accurate-mode sweeps (anchor weight %g), %s, %d frames of t in [0, 1] per pair\n",
                args.options.anchor_weight, args.warm_start ? "warm-started" : "each frame from its fast result",
                args.frames);
  } else {
    std::printf("fast-mode sweeps, %d frames of t in [0, 1] per pair\n", args.frames);
  }
  if (args.sequence) std::printf("keys in order through a shape manifold (KeyframeSequence weights)\n");
  std::printf("%-20s %-30s %7s %6s %7s %6s %7s %10s %10s %8s%s %6s\n", "set", "pair", "ratio", "at t", "vertex", "spike",
              "shape", "lendev us", "lendev lin", "ms/frame", args.sequence ? " vb ratio" : "", "rings");
  for (const std::string& folder : args.folders) {
    benchmarks::PoseSet set = benchmarks::read_pose_set(folder_name(folder), folder);
    if (args.decimate > 0) set = benchmarks::decimate_pose_set(set, args.decimate);
    const std::string name = folder_name(folder) + (args.decimate > 0 ? "-" + std::to_string(set.vertex_count()) : "");
    const MeshTopology topology = MeshTopology::from_polygons(set.vertex_count(), set.corner_vertices, set.polygon_sizes);
    const RowMatrix features = pose_features(topology, set.poses);
    const detail::VertexRings rings = detail::vertex_rings(topology);
    const int n = static_cast<int>(set.poses.rows());
    std::vector<std::pair<int, int>> pairs = args.pairs;
    if (pairs.empty()) {
      for (int i = 0; i + 1 < n; ++i) pairs.emplace_back(i, i + 1);
    }
    Reconstructor reconstructor(topology, args.options);
    std::unique_ptr<ShapeManifold> manifold;
    std::unique_ptr<KeyframeSequence> sequence;
    if (args.sequence) {
      ShapeManifoldOptions options;
      options.reconstruction = args.options;
      manifold = std::make_unique<ShapeManifold>(topology, set.poses, options);
      std::vector<int> order(n);
      for (int k = 0; k < n; ++k) order[k] = k;
      sequence = std::make_unique<KeyframeSequence>(n, order);
    }
    double worst = 0.0, worst_spike = 1.0, worst_shape = 0.0, worst_vertex_blend = 0.0, ours = 0.0, linear = 0.0;
    for (const auto& [i, j] : pairs) {
      if (i < 0 || j < 0 || i >= n || j >= n) throw std::invalid_argument(name + ": pair outside the set's poses");
      const auto start = std::chrono::steady_clock::now();
      if (args.sequence && j != i + 1) throw std::invalid_argument("--sequence measures consecutive pairs only");
      const std::vector<Points> frames =
          args.sequence ? sequence_frames(*manifold, *sequence, i, args.frames)
                        : pair_frames(topology, reconstructor, features, set.poses, i, j, args.frames, args.warm_start);
      const PairFigures figures = measure(topology, frames, features, set.poses, i, j);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / args.frames;
      const std::string pair = std::to_string(i) + "->" + std::to_string(j) + " (" +
                               set.files[i].substr(set.files[i].find_last_of('/') + 1) + ">" +
                               set.files[j].substr(set.files[j].find_last_of('/') + 1) + ")";
      std::printf("%-20s %-30s %7.2f %6.3f %7d %6.2f %7.2f %9.3f%% %9.3f%% %8.0f", name.c_str(), pair.c_str(), figures.ratio,
                  figures.t_at_largest, figures.vertex_at_largest, figures.spike, figures.shape_ratio, 100 * figures.lendev_ours,
                  100 * figures.lendev_linear, ms);
      if (args.sequence) {
        const double vertex_blend =
            measure(topology, vertex_blend_frames(set.poses, *sequence, i, args.frames), features, set.poses, i, j).ratio;
        worst_vertex_blend = std::max(worst_vertex_blend, vertex_blend);
        std::printf(" %8.2f", vertex_blend);
      }
      std::printf(" %6d\n", rings_closed_differently(rings, features, i, j));
      if (args.steps) {
        std::printf("  steps / median:");
        for (double step : figures.steps) std::printf(" %.2f", step);
        std::printf("\n");
      }
      worst = std::max(worst, figures.ratio);
      worst_shape = std::max(worst_shape, figures.shape_ratio);
      worst_spike = std::max(worst_spike, figures.spike);
      ours += figures.lendev_ours / pairs.size();
      linear += figures.lendev_linear / pairs.size();
    }
    std::printf("%-20s %-30s %7.2f %6s %7s %6.2f %7.2f %9.3f%% %9.3f%%", name.c_str(), "ALL", worst, "", "", worst_spike, worst_shape,
                100 * ours, 100 * linear);
    if (args.sequence) std::printf(" %8s %8.2f", "", worst_vertex_blend);
    std::printf("   (worst ratios, mean lendev over %zu pairs)\n", pairs.size());
  }
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "sweep_benchmark: %s\n", error.what());
  return 1;
}
