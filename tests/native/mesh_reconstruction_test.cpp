#include "shape_manifold/mesh_reconstruction.h"

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/rigid_alignment.h"
#include "shape_manifold/shell_energy.h"
#include "expect_invalid.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <cctype>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

namespace shape_manifold::test {
namespace {

// Every positional comparison is relative to the bounding-box diagonal of the shape compared.
constexpr double kRelativeTolerance = 1e-6;

double degrees(double radians) { return radians * 180.0 / M_PI; }
double radians(double degrees) { return degrees * M_PI / 180.0; }

ReconstructionOptions options_for(ReconstructionMode mode) {
  ReconstructionOptions options;
  options.mode = mode;
  return options;
}

// As options_for(), with accurate mode iterated to rounding: warm and cold starts meet one minimum
// only as closely as the stopping tolerance lets them.
ReconstructionOptions converged_options_for(ReconstructionMode mode) {
  ReconstructionOptions options = options_for(mode);
  options.shell_tolerance = 1e-12;
  return options;
}

const char* mode_name(ReconstructionMode mode) { return mode == ReconstructionMode::Fast ? "Fast" : "Accurate"; }

const std::vector<ReconstructionMode> kModes = {ReconstructionMode::Fast, ReconstructionMode::Accurate};

// Tests that must hold in either mode.
class ModeTest : public ::testing::TestWithParam<ReconstructionMode> {};

INSTANTIATE_TEST_SUITE_P(Modes, ModeTest, ::testing::ValuesIn(kModes),
                         [](const ::testing::TestParamInfo<ReconstructionMode>& mode) { return mode_name(mode.param); });

// The features of the weighted blend (1 - t) A + t B and the matching vertex-space blend, the
// reference a caller places such a frame on.
struct Blend {
  Eigen::VectorXd features;
  Points reference;
};

Blend blend(const RowMatrix& features, const Points& a, const Points& b, double t) {
  return {((1.0 - t) * features.row(0) + t * features.row(1)).transpose(), (1.0 - t) * a + t * b};
}

// ---------------------------------------------------------------------------------------------------
// Round trips: the features of a pose describe that pose, so they must rebuild it.

using RoundTripCase = std::tuple<MeshFamily, ReconstructionMode>;

class RoundTripTest : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(RoundTripTest, FeaturesOfAPoseRebuildItOnARigidlyMovedReference) {
  const auto& [family, mode] = GetParam();
  const Points& pose = family.mesh.positions;
  const MeshTopology topology = family.mesh.topology();
  std::mt19937 random(41);
  const Points reference = moved(pose, random_motion(random, 3.0));
  const ReconstructionResult result =
      reconstruct_mesh(topology, mesh_features(topology, pose), reference, options_for(mode));
  const double diagonal = bounding_box_diagonal(pose);
  EXPECT_LE(max_distance_after_alignment(result.positions, pose), kRelativeTolerance * diagonal) << "shape";
  EXPECT_LE(max_vertex_distance(result.positions, reference), kRelativeTolerance * diagonal) << "placement";
  EXPECT_LT(result.report.max_relative_length_error, kRelativeTolerance);
  EXPECT_EQ(result.report.repaired_triangles, 0);
  EXPECT_TRUE(result.report.converged);
}

INSTANTIATE_TEST_SUITE_P(Families, RoundTripTest,
                         ::testing::Combine(::testing::ValuesIn(mesh_families()), ::testing::ValuesIn(kModes)),
                         [](const ::testing::TestParamInfo<RoundTripCase>& round_trip) {
                           return std::get<0>(round_trip.param).name + "_" + mode_name(std::get<1>(round_trip.param));
                         });

struct DatasetCase {
  std::string folder;
  std::size_t max_poses;  // the 29k-vertex face set is sampled to keep the suite quick
};

void PrintTo(const DatasetCase& dataset, std::ostream* out) { *out << dataset.folder; }

class DatasetRoundTripTest : public ::testing::TestWithParam<DatasetCase> {};

TEST_P(DatasetRoundTripTest, EveryPoseRebuildsFromItsUnwrappedFeaturesInFastMode) {
  SKIP_WITHOUT_DATASET(GetParam().folder);
  const PoseSet set = load_pose_set(GetParam().folder, GetParam().max_poses);
  const MeshTopology topology = set.topology();
  // Features as the pipeline blends them: unwrapped across the set, so angles may be shifted by 2 pi.
  const RowMatrix features = pose_features(topology, stack_poses(set.poses));
  Reconstructor reconstructor(topology);
  for (std::size_t j = 0; j < set.poses.size(); ++j) {
    const ReconstructionResult result = reconstructor.reconstruct(features.row(j).transpose(), set.poses[j], false);
    EXPECT_LE(max_distance_after_alignment(result.positions, set.poses[j]),
              kRelativeTolerance * bounding_box_diagonal(set.poses[j]))
        << set.files[j];
  }
}

INSTANTIATE_TEST_SUITE_P(SharedSets, DatasetRoundTripTest,
                         ::testing::Values(DatasetCase{"lion-poses", 100}, DatasetCase{"cat-poses", 100},
                                           DatasetCase{"horse-poses", 100}, DatasetCase{"wolf", 100},
                                           DatasetCase{"face-poses", 3}),
                         [](const ::testing::TestParamInfo<DatasetCase>& dataset) {
                           std::string name = dataset.param.folder;
                           for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return name;
                         });

// ---------------------------------------------------------------------------------------------------
// Sweeps between two poses move evenly: no frame jumps (pops) where blended features contradict each
// other. Step k: the largest vertex displacement between frames k and k + 1.

std::vector<double> sweep_steps(const PoseSet& set, int frames) {
  const MeshTopology topology = set.topology();
  const RowMatrix features = pose_features(topology, stack_poses(set.poses));
  Reconstructor reconstructor(topology);
  std::vector<double> steps;
  Points previous;
  for (int f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / (frames - 1);
    const Blend b = blend(features, set.poses[0], set.poses[1], t);
    Points x = reconstructor.reconstruct(b.features, b.reference).positions;
    if (f > 0) steps.push_back((x - previous).rowwise().norm().maxCoeff());
    previous = std::move(x);
  }
  return steps;
}

// Face poses 1 -> 2 open the mouth: the lips' inner strip unfolds from about +-pi, its blended angles
// contradict each other, and the chin hangs on that strip alone. The frames there follow the vertex
// blend instead, so the chin turns with it and no frame jumps (issue 13's bound: 2 x the median step).
TEST(Reconstruction, FaceSweepOpeningTheMouthMovesEvenly) {
  SKIP_WITHOUT_DATASET("face-poses");
  std::vector<double> steps = sweep_steps(load_pose_set("face-poses", 2), 17);
  const double largest = *std::max_element(steps.begin(), steps.end());
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  EXPECT_LE(largest, 2.0 * steps[steps.size() / 2]);
}

// ---------------------------------------------------------------------------------------------------
// Placement on the reference.

const MeshFamily& family(const std::string& name) {
  for (const MeshFamily& f : mesh_families()) {
    if (f.name == name) return f;
  }
  throw std::out_of_range("no mesh family " + name);
}

TEST(Reconstruction, EachPieceIsPlacedOnItsOwnPartOfTheReference) {
  const TestMesh& mesh = family("two_pieces").mesh;
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(43);
  const RigidMotion motions[2] = {random_motion(random, 4.0), random_motion(random, 4.0)};
  Points reference = mesh.positions;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    reference.row(v) = moved(mesh.positions.row(v), motions[topology.vertex_piece()[v]]).row(0);
  }
  const ReconstructionResult result = reconstruct_mesh(topology, mesh_features(topology, mesh.positions), reference);
  EXPECT_LE(max_vertex_distance(result.positions, reference), kRelativeTolerance * bounding_box_diagonal(reference));
}

TEST(Reconstruction, PlacementWeightsLeaveOutReferenceVerticesOfWeightZero) {
  const TestMesh& mesh = family("closed").mesh;
  const MeshTopology topology = mesh.topology();
  std::mt19937 random(47);
  const Points target = moved(mesh.positions, random_motion(random, 2.0));
  Points reference = target;
  ReconstructionOptions options;
  options.placement_weights = Eigen::VectorXd::Ones(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); v += 3) {
    reference.row(v).array() += 0.5;  // a part of the reference the caller does not trust
    options.placement_weights[v] = 0.0;
  }
  const ReconstructionResult result =
      reconstruct_mesh(topology, mesh_features(topology, mesh.positions), reference, options);
  EXPECT_LE(max_vertex_distance(result.positions, target), kRelativeTolerance * bounding_box_diagonal(target));
}

TEST(Reconstruction, LooseVertexTakesItsReferencePosition) {
  const int loose = 20;  // where mesh_families() put it
  const TestMesh& mesh = family("loose_vertex").mesh;
  const MeshTopology topology = mesh.topology();
  ASSERT_EQ(topology.vertex_piece()[loose], -1);
  Points reference = mesh.positions;
  reference.row(loose) << -4.0, 2.5, 9.0;  // anywhere: nothing ties it to the surface
  for (ReconstructionMode mode : kModes) {
    const ReconstructionResult result =
        reconstruct_mesh(topology, mesh_features(topology, mesh.positions), reference, options_for(mode));
    EXPECT_TRUE(result.positions.row(loose) == reference.row(loose)) << mode_name(mode);
  }
}

// ---------------------------------------------------------------------------------------------------
// Large rotations between keyframes: blending features turns parts, blending vertices collapses them.

TEST_P(ModeTest, BarHalfwayBetweenStraightAnd270DegreesIsTwisted135Degrees) {
  const Bar bar = box_bar(40, 20.0, 0.5);
  const MeshTopology topology = bar.mesh.topology();
  const Points straight = twisted(bar, 0.0), wrung = twisted(bar, radians(270.0));
  ASSERT_NEAR(degrees(twist_angle(bar, wrung)), 270.0, 1e-9) << "the measure itself";
  const Blend half = blend(pose_features(topology, stack_poses({straight, wrung})), straight, wrung, 0.5);
  const double end_radius = ring_radius(bar, straight, bar.segments);
  EXPECT_LT(ring_radius(bar, half.reference, bar.segments), 0.8 * end_radius) << "vertex blending shrinks the end";

  const ReconstructionResult result = reconstruct_mesh(topology, half.features, half.reference, options_for(GetParam()));
  EXPECT_LE(result.report.max_relative_length_error, 0.01);
  // Not exactly 135: the blended helix lengths are longer than a 135-degree twist's, and twisting further
  // is how the bar realises them.
  EXPECT_NEAR(degrees(twist_angle(bar, result.positions)), 135.0, 5.0);
  EXPECT_NEAR(ring_radius(bar, result.positions, bar.segments), end_radius, 0.01 * end_radius);
}

TEST_P(ModeTest, StripHalfwayBetweenFlatAnd300DegreesIsA150DegreeArc) {
  const Strip strip = flat_strip(60, 3);
  const MeshTopology topology = strip.mesh.topology();
  const Points flat = strip.mesh.positions, curl = curled(strip, radians(300.0));
  ASSERT_NEAR(degrees(curl_angle(strip, curl)), 300.0, 1e-9) << "the measure itself";
  const Blend half = blend(pose_features(topology, stack_poses({flat, curl})), flat, curl, 0.5);

  const ReconstructionResult result = reconstruct_mesh(topology, half.features, half.reference, options_for(GetParam()));
  EXPECT_LE(result.report.max_relative_length_error, 0.01);
  EXPECT_NEAR(degrees(curl_angle(strip, result.positions)), 150.0, 1.0);
  const double length_of_blend = mean_edge_length(topology, half.reference), length = mean_edge_length(topology, flat);
  EXPECT_LT(length_of_blend, 0.9 * length) << "vertex blending shortens the strip's edges";
  EXPECT_NEAR(mean_edge_length(topology, result.positions), length, 0.01 * length);
}

// ---------------------------------------------------------------------------------------------------
// Sequences: warm starts and threads change the work done, never the answer.

// A slow walk (t = 0.3, 0.32, ...) between a sphere and a strongly stretched, bent copy of it: a blend
// that no mesh realises, so that the accurate mode has work to do and each frame's result is a good
// start for the next.
struct Sequence {
  MeshTopology topology;
  RowMatrix features;
  RowMatrix references;
  double diagonal;
};

Points stretched_and_bent(const Points& sphere) {
  Points out = sphere;
  for (Eigen::Index v = 0; v < out.rows(); ++v) {
    out(v, 0) *= 1.8;
    out(v, 2) *= 0.5 + 0.3 * std::sin(3.0 * out(v, 1));
  }
  return wobbled(out);
}

Sequence sphere_walk(int count) {
  const TestMesh sphere = icosphere(2);
  const Points a = sphere.positions, b = stretched_and_bent(a);
  Sequence sequence{sphere.topology(), {}, {}, bounding_box_diagonal(b)};
  const RowMatrix keys = pose_features(sequence.topology, stack_poses({a, b}));
  std::vector<Points> references;
  sequence.features.resize(count, keys.cols());
  for (int f = 0; f < count; ++f) {
    const Blend frame = blend(keys, a, b, 0.3 + 0.02 * f);
    sequence.features.row(f) = frame.features.transpose();
    references.push_back(frame.reference);
  }
  sequence.references = stack_poses(references);
  return sequence;
}

// With the pull towards each frame's fast result (the default), that result is already a good start
// and a warm one saves little on this short walk: the iteration count is compared for the shell
// energy alone, where the previous frame's minimum is the far better start.
TEST_P(ModeTest, WarmStartsAlongABlendSequenceMatchColdStartsWithNoMoreIterations) {
  const Sequence sequence = sphere_walk(8);
  for (const double anchor_weight : {ReconstructionOptions().anchor_weight, 0.0}) {
    ReconstructionOptions options = converged_options_for(GetParam());
    options.anchor_weight = anchor_weight;
    Reconstructor warm(sequence.topology, options), cold(sequence.topology, options);
    int warm_iterations = 0, cold_iterations = 0, warm_started = 0;
    for (Eigen::Index f = 0; f < sequence.features.rows(); ++f) {
      const Eigen::VectorXd features = sequence.features.row(f).transpose();
      const Points reference = unstack_pose(sequence.references, f);
      const ReconstructionResult w = warm.reconstruct(features, reference, true);
      const ReconstructionResult c = cold.reconstruct(features, reference, false);
      EXPECT_FALSE(c.report.warm_started);
      EXPECT_LE(max_vertex_distance(w.positions, c.positions), kRelativeTolerance * sequence.diagonal)
          << "frame " << f << ", anchor weight " << anchor_weight;
      warm_iterations += w.report.shell_iterations;
      cold_iterations += c.report.shell_iterations;
      warm_started += w.report.warm_started;
    }
    if (anchor_weight == 0.0) EXPECT_LE(warm_iterations, cold_iterations);
    // The fast mode is a direct solve; the accurate mode should take up the previous frame on this walk.
    if (GetParam() == ReconstructionMode::Fast) EXPECT_EQ(warm_started, 0);
    else EXPECT_GT(warm_started, 0) << "the walk did not exercise warm starts, anchor weight " << anchor_weight;
  }
}

// At the default tolerance a warm start stops elsewhere than a cold one, but not visibly so: the
// stopping test keeps both within a thousandth of the diagonal of the minimum.
TEST_P(ModeTest, AtTheDefaultToleranceWarmAndColdStartsAgreeToAThousandthOfTheDiagonal) {
  const Sequence sequence = sphere_walk(8);
  Reconstructor warm(sequence.topology, options_for(GetParam())), cold(sequence.topology, options_for(GetParam()));
  for (Eigen::Index f = 0; f < sequence.features.rows(); ++f) {
    const Eigen::VectorXd features = sequence.features.row(f).transpose();
    const Points reference = unstack_pose(sequence.references, f);
    const ReconstructionResult w = warm.reconstruct(features, reference, true);
    const ReconstructionResult c = cold.reconstruct(features, reference, false);
    EXPECT_TRUE(w.report.converged && c.report.converged) << "frame " << f;
    EXPECT_LE(max_vertex_distance(w.positions, c.positions), 1e-3 * sequence.diagonal) << "frame " << f;
  }
}

TEST(Reconstruction, ResetWarmStartMakesTheNextFrameCold) {
  const Sequence sequence = sphere_walk(2);
  Reconstructor reconstructor(sequence.topology);
  const Eigen::VectorXd features = sequence.features.row(1).transpose();
  const Points reference = unstack_pose(sequence.references, 1);
  reconstructor.reconstruct(features, reference);
  reconstructor.reset_warm_start();
  EXPECT_FALSE(reconstructor.reconstruct(features, reference).report.warm_started);
}

TEST_P(ModeTest, SequenceEqualsFrameByFrameReconstructionOnOneOrTwoThreads) {
  const Sequence sequence = sphere_walk(8);
  const Reconstructor prototype(sequence.topology, converged_options_for(GetParam()));
  const SequenceResult one = reconstruct_sequence(prototype, sequence.features, sequence.references, 1);
  const SequenceResult two = reconstruct_sequence(prototype, sequence.features, sequence.references, 2);
  const SequenceResult two_again = reconstruct_sequence(prototype, sequence.features, sequence.references, 2);
  ASSERT_EQ(one.reports.size(), static_cast<std::size_t>(sequence.features.rows()));
  EXPECT_TRUE(two.positions == two_again.positions) << "the same thread count must give the same bits";
  Reconstructor single(prototype);
  for (Eigen::Index f = 0; f < sequence.features.rows(); ++f) {
    const ReconstructionResult frame =
        single.reconstruct(sequence.features.row(f).transpose(), unstack_pose(sequence.references, f), true);
    EXPECT_LE(max_vertex_distance(unstack_pose(one.positions, f), frame.positions), 1e-12 * sequence.diagonal)
        << "frame " << f;
    EXPECT_EQ(one.reports[f].shell_iterations, frame.report.shell_iterations) << "frame " << f;
    EXPECT_LE(max_vertex_distance(unstack_pose(two.positions, f), frame.positions), kRelativeTolerance * sequence.diagonal)
        << "frame " << f;
  }
}

// ---------------------------------------------------------------------------------------------------
// One reconstructor shared by several threads.

TEST_P(ModeTest, OneReconstructorCalledFromFourThreadsAtOnceGivesTheSerialResults) {
  const TestMesh grid = open_grid(29, 29);  // 900 vertices
  const Points bent = wobbled(grid.positions);
  const MeshTopology topology = grid.topology();
  const RowMatrix features = pose_features(topology, stack_poses({grid.positions, bent}));
  constexpr int kThreads = 4, kCallsPerThread = 2;
  std::vector<Blend> blends;
  for (int i = 0; i < kThreads * kCallsPerThread; ++i) {
    blends.push_back(blend(features, grid.positions, bent, static_cast<double>(i) / (kThreads * kCallsPerThread - 1)));
  }
  Reconstructor reconstructor(topology, options_for(GetParam()));
  std::vector<Points> serial, concurrent(blends.size());
  for (const Blend& b : blends) serial.push_back(reconstructor.reconstruct(b.features, b.reference, false).positions);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int c = 0; c < kCallsPerThread; ++c) {
        const std::size_t i = static_cast<std::size_t>(c * kThreads + t);
        concurrent[i] = reconstructor.reconstruct(blends[i].features, blends[i].reference, false).positions;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (std::size_t i = 0; i < blends.size(); ++i) {
    EXPECT_LE(max_vertex_distance(concurrent[i], serial[i]), 1e-12 * bounding_box_diagonal(serial[i])) << "blend " << i;
  }
}

// ---------------------------------------------------------------------------------------------------
// Cancellation from another thread (a bake's Esc, a Ctrl+C).

TEST_P(ModeTest, ARequestedCancellationStopsBeforeAnyFrameAndAnUnrequestedOneChangesNothing) {
  const Sequence sequence = sphere_walk(4);
  const Reconstructor prototype(sequence.topology, options_for(GetParam()));
  Cancellation requested, unrequested;
  requested.request();
  for (int threads : {1, 2}) {
    EXPECT_THROW(reconstruct_sequence(prototype, sequence.features, sequence.references, threads, &requested), Cancelled);
    const SequenceResult plain = reconstruct_sequence(prototype, sequence.features, sequence.references, threads);
    const SequenceResult given = reconstruct_sequence(prototype, sequence.features, sequence.references, threads, &unrequested);
    EXPECT_TRUE(given.positions == plain.positions) << threads << " thread(s)";
  }
  Reconstructor single(prototype);
  const Points reference = unstack_pose(sequence.references, 0);
  EXPECT_THROW(single.reconstruct(sequence.features.row(0).transpose(), reference, true, &requested), Cancelled);
  // The cancelled call left no warm state behind: the next frame is the one a fresh reconstructor gives.
  Reconstructor fresh(prototype);
  EXPECT_TRUE(single.reconstruct(sequence.features.row(0).transpose(), reference).positions ==
              fresh.reconstruct(sequence.features.row(0).transpose(), reference).positions);
}

TEST(Reconstruction, ACancellationRequestedWhileAccurateModeIteratesStopsItThere) {
  // One accurate frame iterated to rounding (a second or more here): a request from another thread
  // once it runs ends it with Cancelled rather than a result.
  const TestMesh grid = open_grid(59, 59);
  const Points bent = wobbled(grid.positions);
  const MeshTopology topology = grid.topology();
  const Blend half = blend(pose_features(topology, stack_poses({grid.positions, bent})), grid.positions, bent, 0.5);
  ReconstructionOptions options = options_for(ReconstructionMode::Accurate);
  options.shell_tolerance = 0.0;
  options.max_shell_iterations = 1000000;
  options.anchor_weight = 0.0;
  Reconstructor reconstructor(topology, options);
  Cancellation cancellation;
  std::atomic<bool> started{false};
  std::exception_ptr outcome;
  int iterations = -1;
  std::thread solving([&] {
    try {
      started = true;
      iterations = reconstructor.reconstruct(half.features, half.reference, false, &cancellation).report.shell_iterations;
    } catch (...) {
      outcome = std::current_exception();
    }
  });
  while (!started) std::this_thread::yield();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  cancellation.request();
  solving.join();
  ASSERT_TRUE(outcome) << "the frame ended on its own after " << iterations << " iterations, before the request";
  EXPECT_THROW(std::rethrow_exception(outcome), Cancelled);
}

// ---------------------------------------------------------------------------------------------------
// Blends that no mesh realises exactly.

TEST(Reconstruction, AccurateModeEndsAtNoHigherEnergyThanFastOnARealBlend) {
  SKIP_WITHOUT_DATASET("lion-poses");
  const PoseSet lion = load_pose_set("lion-poses", 2);  // lion-01 and lion-02
  const MeshTopology topology = lion.topology();
  const Blend half = blend(pose_features(topology, stack_poses(lion.poses)), lion.poses[0], lion.poses[1], 0.5);
  const ReconstructionResult fast = reconstruct_mesh(topology, half.features, half.reference);
  const ReconstructionResult accurate =
      reconstruct_mesh(topology, half.features, half.reference, options_for(ReconstructionMode::Accurate));
  for (const ReconstructionResult* result : {&fast, &accurate}) {
    ASSERT_TRUE(result->positions.allFinite());
    const double energy = shell_energy(topology, result->positions, half.features);
    EXPECT_NEAR(result->report.energy, energy, 1e-9 * energy) << "the reported energy is the result's";
  }
  EXPECT_LE(accurate.report.energy, fast.report.energy);
  EXPECT_GT(accurate.report.shell_iterations, 0);
}

// Triangles whose three lengths cannot form a triangle, counted directly from the lengths.
int impossible_triangles(const MeshTopology& topology, const Eigen::VectorXd& lengths) {
  int count = 0;
  for (int t = 0; t < topology.triangle_count(); ++t) {
    const double a = lengths[topology.triangle_edges()(t, 0)], b = lengths[topology.triangle_edges()(t, 1)],
                 c = lengths[topology.triangle_edges()(t, 2)];
    count += a >= b + c || b >= a + c || c >= a + b;
  }
  return count;
}

TEST_P(ModeTest, LengthsBreakingTriangleInequalitiesAreRepairedAndCounted) {
  const TestMesh& mesh = family("closed").mesh;
  const MeshTopology topology = mesh.topology();
  const int E = topology.edge_count();
  Eigen::VectorXd features = mesh_features(topology, mesh.positions);
  for (int e = 0; e < E; e += 7) features[E + e] *= 5.0;
  const int impossible = impossible_triangles(topology, features.tail(E));
  ASSERT_GT(impossible, 0);
  const ReconstructionResult result = reconstruct_mesh(topology, features, mesh.positions, options_for(GetParam()));
  EXPECT_GE(result.report.repaired_triangles, impossible);
  EXPECT_TRUE(result.positions.allFinite());
  EXPECT_TRUE(std::isfinite(result.report.energy));
}

// ---------------------------------------------------------------------------------------------------
// Degenerate meshes the topology accepts: each reconstructs in both modes, finite and without a crash.

struct DegenerateCase {
  std::string name;
  TestMesh mesh;
};
void PrintTo(const DegenerateCase& c, std::ostream* out) { *out << c.name; }

TestMesh polygons(std::vector<double> xyz, std::vector<int> corners, std::vector<int> sizes) {
  TestMesh mesh;
  mesh.positions = Eigen::Map<const Points>(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
  mesh.corners = std::move(corners);
  mesh.sizes = std::move(sizes);
  return mesh;
}

// `mesh` with polygon `polygon` given a second time, corners in the same order.
TestMesh with_doubled_polygon(TestMesh mesh, int polygon) {
  int first = 0;
  for (int p = 0; p < polygon; ++p) first += mesh.sizes[p];
  const std::vector<int> copy(mesh.corners.begin() + first, mesh.corners.begin() + first + mesh.sizes[polygon]);
  mesh.corners.insert(mesh.corners.end(), copy.begin(), copy.end());
  mesh.sizes.push_back(mesh.sizes[polygon]);
  return mesh;
}

const std::vector<DegenerateCase>& degenerate_cases() {
  static const std::vector<DegenerateCase> cases = {
      {"doubled_triangle", polygons({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2, 0, 1, 2}, {3, 3})},
      {"pillow", polygons({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2, 0, 2, 1}, {3, 3})},
      {"doubled_quad", polygons({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, {0, 1, 2, 3, 0, 1, 2, 3}, {4, 4})},
      {"grid_with_a_duplicate_triangle", with_doubled_polygon(open_grid(3, 3), 4)},
      {"sphere_with_a_doubled_face", with_doubled_polygon(icosphere(1), 7)},
      {"zero_area_triangle", polygons({0, 0, 0, 1, 0, 0, 2, 0, 0, 1, 1, 0}, {0, 1, 3, 0, 2, 1}, {3, 3})},
      {"coincident_vertices", polygons({0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0}, {0, 1, 2, 0, 3, 1}, {3, 3})},
      {"book_of_three_pages", polygons({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1}, {0, 1, 2, 1, 0, 3, 0, 1, 4},
                                       {3, 3, 3})},
      {"bowtie", polygons({0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0}, {0, 1, 2, 0, 3, 4}, {3, 3})},
      {"non_manifold_fin", family("non_manifold_edge").mesh},
  };
  return cases;
}

class DegenerateTest : public ::testing::TestWithParam<std::tuple<DegenerateCase, ReconstructionMode>> {};

void expect_sound(const ReconstructionResult& result) {
  EXPECT_TRUE(result.positions.allFinite());
  EXPECT_TRUE(std::isfinite(result.report.energy));
  EXPECT_TRUE(std::isfinite(result.report.max_relative_length_error));
}

TEST_P(DegenerateTest, OwnFeaturesAndABlendReconstructFinite) {
  const auto& [degenerate, mode] = GetParam();
  const MeshTopology topology = degenerate.mesh.topology();
  std::mt19937 random(59);
  const Points other = jittered(degenerate.mesh.positions, 0.2, random);
  const RowMatrix features = pose_features(topology, stack_poses({degenerate.mesh.positions, other}));
  Reconstructor reconstructor(topology, options_for(mode));
  const ReconstructionResult own = reconstructor.reconstruct(features.row(0).transpose(), degenerate.mesh.positions);
  expect_sound(own);
  const Blend half = blend(features, degenerate.mesh.positions, other, 0.5);
  expect_sound(reconstructor.reconstruct(half.features, half.reference));
}

INSTANTIATE_TEST_SUITE_P(Degenerate, DegenerateTest,
                         ::testing::Combine(::testing::ValuesIn(degenerate_cases()), ::testing::ValuesIn(kModes)),
                         [](const ::testing::TestParamInfo<DegenerateTest::ParamType>& param) {
                           return std::get<0>(param.param).name + "_" + mode_name(std::get<1>(param.param));
                         });

// ---------------------------------------------------------------------------------------------------
// Bad input.

TEST(Reconstruction, RejectsBadInput) {
  const TestMesh& mesh = family("closed").mesh;
  const MeshTopology topology = mesh.topology();
  const Eigen::VectorXd features = mesh_features(topology, mesh.positions);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd nan_features = features;
  nan_features[3] = nan;
  Points nan_reference = mesh.positions;
  nan_reference(2, 0) = nan;
  Reconstructor reconstructor(topology);
  EXPECT_THROW(reconstructor.reconstruct(features.head(features.size() - 2), mesh.positions), std::invalid_argument);
  EXPECT_THROW(reconstructor.reconstruct(nan_features, mesh.positions), std::invalid_argument);
  EXPECT_THROW(reconstructor.reconstruct(features, mesh.positions.topRows(mesh.vertex_count() - 1)), std::invalid_argument);
  EXPECT_THROW(reconstructor.reconstruct(features, nan_reference), std::invalid_argument);

  ReconstructionOptions negative;
  negative.placement_weights = Eigen::VectorXd::Ones(mesh.vertex_count());
  negative.placement_weights[5] = -0.5;
  ReconstructionOptions wrong_size;
  wrong_size.placement_weights = Eigen::VectorXd::Ones(mesh.vertex_count() + 1);
  EXPECT_THROW(Reconstructor(topology, negative), std::invalid_argument);
  EXPECT_THROW(Reconstructor(topology, wrong_size), std::invalid_argument);
  ReconstructionOptions three_threads;
  three_threads.threads = 3;
  EXPECT_THROW(Reconstructor(topology, three_threads), std::invalid_argument);
  EXPECT_THROW(reconstruct_mesh(topology, features, mesh.positions, negative), std::invalid_argument);

  const RowMatrix frames = features.transpose().replicate(3, 1);
  const RowMatrix references = stack_poses({mesh.positions, mesh.positions, mesh.positions});
  EXPECT_THROW(reconstruct_sequence(reconstructor, frames, references.topRows(2), 1), std::invalid_argument);
  EXPECT_THROW(reconstruct_sequence(reconstructor, frames.leftCols(frames.cols() - 1), references, 1), std::invalid_argument);
  RowMatrix nan_frames = frames;
  nan_frames(1, 0) = nan;
  EXPECT_THROW(reconstruct_sequence(reconstructor, nan_frames, references, 2), std::invalid_argument);
}

TEST(Reconstruction, RejectsOptionsOutOfRangeNamingTheField) {
  const MeshTopology topology = family("closed").mesh.topology();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  ReconstructionOptions iterations, tolerance, bending, misfit;
  iterations.max_shell_iterations = -1;
  tolerance.shell_tolerance = nan;
  bending.bending_weight = inf;
  misfit.misfit_scale = -0.5;
  expect_invalid([&] { Reconstructor(topology, iterations); }, {"ReconstructionOptions.max_shell_iterations", "-1"});
  expect_invalid([&] { Reconstructor(topology, tolerance); }, {"ReconstructionOptions.shell_tolerance", "nan"});
  expect_invalid([&] { Reconstructor(topology, bending); }, {"ReconstructionOptions.bending_weight", "inf"});
  expect_invalid([&] { Reconstructor(topology, misfit); }, {"ReconstructionOptions.misfit_scale", "-0.5"});
  expect_invalid([&] { Reconstructor(topology).with_options(bending); }, {"ReconstructionOptions.bending_weight"});
}

TEST(Reconstruction, RejectsNegativeTargetLengthsNamingTheEdge) {
  const TestMesh& mesh = family("closed").mesh;
  const MeshTopology topology = mesh.topology();
  const int E = topology.edge_count();
  Eigen::VectorXd features = mesh_features(topology, mesh.positions);
  features[E + 4] = -0.5;
  expect_invalid([&] { reconstruct_mesh(topology, features, mesh.positions); },
                 {"entry " + std::to_string(E + 4), "target length of edge 4", "-0.5", ">= 0"});
  expect_invalid([&] { ShellEnergy(topology, features); }, {"target length of edge 4"});
}

TEST(Reconstruction, RejectsReferencesTooLargeToComputeWith) {
  const TestMesh& mesh = family("closed").mesh;
  const MeshTopology topology = mesh.topology();
  const Eigen::VectorXd features = mesh_features(topology, mesh.positions);
  Points reference = mesh.positions;
  reference(3, 2) = -1e80;
  expect_invalid([&] { reconstruct_mesh(topology, features, reference); }, {"reference row 3", "too large"});
}

}  // namespace
}  // namespace shape_manifold::test
