#include "manifold/still_regions.h"

#include "shape_manifold/keyframe_sequence.h"
#include "shape_manifold/rigid_alignment.h"
#include "shape_manifold/shape_manifold.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace shape_manifold::test {
namespace {

int count(const std::vector<char>& flags) { return static_cast<int>(std::count(flags.begin(), flags.end(), 1)); }

// Weights of the keys in order 0, 1, 2, 3 at `steps` parameters per segment (negative weights included).
RowMatrix keys_in_order(int steps) {
  const KeyframeSequence sequence(4, {0, 1, 2, 3}, false);
  return sequence.weights(sequence.parameters_per_segment(steps));
}

double worst_untouched_distance(const LocalKeys& keys, const RowMatrix& frames) {
  const Points rest = unstack_pose(keys.keyframes, 0);
  double worst = 0.0;
  for (Eigen::Index f = 0; f < frames.rows(); ++f) {
    const Points frame = unstack_pose(frames, f);
    for (int v = 0; v < keys.topology.vertex_count(); ++v) {
      if (keys.untouched[v]) worst = std::max(worst, (frame.row(v) - rest.row(v)).norm());
    }
  }
  return worst / bounding_box_diagonal(rest);
}

ShapeManifoldOptions holding(bool hold) {
  ShapeManifoldOptions options;
  options.hold_still_vertices = hold;
  return options;
}

class StillRegionsTest : public ::testing::TestWithParam<MeshFamily> {};

TEST_P(StillRegionsTest, HeldVerticesAreTheUntouchedOnes) {
  const LocalKeys keys = local_keys(GetParam().mesh);
  const detail::StillRegions still(keys.topology, keys.keyframes);
  ASSERT_GT(count(keys.untouched), 0) << "the family has no vertex far from both bent parts";
  for (int v = 0; v < keys.topology.vertex_count(); ++v) {
    EXPECT_EQ(still.held()[v], keys.untouched[v] ? 1.0 : 0.0) << "vertex " << v;
  }
  EXPECT_EQ(still.held_count(), count(keys.untouched));
}

TEST_P(StillRegionsTest, UntouchedVerticesStayInEveryFrame) {
  const LocalKeys keys = local_keys(GetParam().mesh);
  ShapeManifold manifold(keys.topology, keys.keyframes, holding(true));
  const RowMatrix weights = keys_in_order(6);
  EXPECT_LE(worst_untouched_distance(keys, manifold.sample_weights(weights).positions), 1e-9);
  RowMatrix previews(weights.rows(), keys.keyframes.cols());
  for (Eigen::Index f = 0; f < weights.rows(); ++f) {
    // Weights that sum to 1 only within the tolerance the manifold accepts hold them as well.
    const Points frame = manifold.preview_weights((1.0 + 5e-7) * weights.row(f).transpose()).positions;
    previews.row(f) = Eigen::Map<const Eigen::RowVectorXd>(frame.data(), frame.size());
  }
  EXPECT_LE(worst_untouched_distance(keys, previews), 1e-9);
}

TEST_P(StillRegionsTest, UnheldTheUntouchedVerticesSway) {
  // What the option is for: the reconstruction alone moves them.
  const LocalKeys keys = local_keys(GetParam().mesh);
  const ShapeManifold manifold(keys.topology, keys.keyframes, holding(false));
  EXPECT_GE(worst_untouched_distance(keys, manifold.sample_weights(keys_in_order(6)).positions), 1e-6);
}

// Largest relative error against the blend's target lengths over the edges from a held vertex to a
// free one, over the frames.
double worst_border_length_error(const LocalKeys& keys, const ShapeManifold& manifold, const RowMatrix& weights,
                                 const RowMatrix& frames) {
  const detail::StillRegions still(keys.topology, keys.keyframes);
  const Eigen::Index E = keys.topology.edge_count();
  double worst = 0.0;
  for (Eigen::Index f = 0; f < frames.rows(); ++f) {
    const Eigen::VectorXd target = manifold.features_for(weights.row(f).transpose()).tail(E);
    const Points frame = unstack_pose(frames, f);
    for (Eigen::Index e = 0; e < E; ++e) {
      const int a = keys.topology.edges()(e, 0), b = keys.topology.edges()(e, 1);
      if (still.held()[a] == still.held()[b]) continue;
      worst = std::max(worst, std::abs((frame.row(b) - frame.row(a)).norm() - target[e]) / target[e]);
    }
  }
  return worst;
}

TEST_P(StillRegionsTest, NoSeamWhereHeldAndFreeVerticesMeet) {
  // The offset that puts the held vertices on the blend is spread over the free ones: the edges between
  // the two keep their lengths about as well as without holding. (Moving the held vertices alone, or
  // spreading the offset the wrong way, makes them up to 1.7 and 2.4 times worse on these families.)
  // Measured on the plain position fit (misfit_scale 0), whose misfit the holding has to take up: where
  // the fit leans on the reference, the frames without holding come closer to their lengths, and the
  // comparison would weigh the reconstruction rather than the holding.
  // With the lean (the default), holding stays within the same bound of the plain fit.
  const LocalKeys keys = local_keys(GetParam().mesh);
  const RowMatrix weights = keys_in_order(6);
  ShapeManifoldOptions with_holding = holding(true), without_holding = holding(false);
  with_holding.reconstruction.misfit_scale = without_holding.reconstruction.misfit_scale = 0.0;
  const ShapeManifold held(keys.topology, keys.keyframes, with_holding), free(keys.topology, keys.keyframes, without_holding);
  const double with = worst_border_length_error(keys, held, weights, held.sample_weights(weights).positions);
  const double without = worst_border_length_error(keys, free, weights, free.sample_weights(weights).positions);
  EXPECT_LE(with, 1.4 * without + 1e-9);
  const ShapeManifold held_by_default(keys.topology, keys.keyframes, holding(true));
  EXPECT_LE(worst_border_length_error(keys, held_by_default, weights, held_by_default.sample_weights(weights).positions),
            1.4 * without + 1e-9);
}

TEST_P(StillRegionsTest, KeyframesAreStillReproduced) {
  const LocalKeys keys = local_keys(GetParam().mesh);
  const ShapeManifold manifold(keys.topology, keys.keyframes, holding(true));
  const SequenceResult frames = manifold.sample_weights(RowMatrix::Identity(4, 4));
  for (int j = 0; j < 4; ++j) {
    const Points key = unstack_pose(keys.keyframes, j);
    EXPECT_LE(max_vertex_distance(unstack_pose(frames.positions, j), key) / bounding_box_diagonal(key), 1e-9) << "key " << j;
  }
}

TEST_P(StillRegionsTest, HoldingMovesFramesByLittleAndEvenly) {
  // Held or not, a frame differs by what the reconstruction would sway the untouched part: a small
  // share of how far the keys move; and no frame-to-frame step grows by much (no frame jumps).
  const LocalKeys keys = local_keys(GetParam().mesh);
  const RowMatrix weights = keys_in_order(16);
  const RowMatrix held = ShapeManifold(keys.topology, keys.keyframes, holding(true)).sample_weights(weights).positions;
  const RowMatrix free = ShapeManifold(keys.topology, keys.keyframes, holding(false)).sample_weights(weights).positions;
  const Points rest = unstack_pose(keys.keyframes, 0);
  double reach = 0.0;
  for (int j = 1; j < 4; ++j) reach = std::max(reach, max_vertex_distance(unstack_pose(keys.keyframes, j), rest));
  double held_step = 0.0, free_step = 0.0;
  for (Eigen::Index f = 0; f < weights.rows(); ++f) {
    EXPECT_LE(max_vertex_distance(unstack_pose(held, f), unstack_pose(free, f)), 0.5 * reach) << "frame " << f;
    if (f == 0) continue;
    held_step = std::max(held_step, max_vertex_distance(unstack_pose(held, f), unstack_pose(held, f - 1)));
    free_step = std::max(free_step, max_vertex_distance(unstack_pose(free, f), unstack_pose(free, f - 1)));
  }
  EXPECT_LE(held_step, 1.25 * free_step);
}

TEST_P(StillRegionsTest, WithoutUntouchedVerticesNothingChanges) {
  const TestMesh& mesh = GetParam().mesh;
  std::mt19937 random(11);
  const double step = 0.1 * mean_edge_length(mesh.topology(), mesh.positions);
  const RowMatrix keyframes = stack_poses({mesh.positions, jittered(mesh.positions, step, random),
                                           jittered(mesh.positions, step, random), jittered(mesh.positions, step, random)});
  const MeshTopology topology = mesh.topology();
  EXPECT_EQ(detail::StillRegions(topology, keyframes).held_count(), 0);
  const RowMatrix weights = keys_in_order(3);
  EXPECT_EQ(ShapeManifold(topology, keyframes, holding(true)).sample_weights(weights).positions,
            ShapeManifold(topology, keyframes, holding(false)).sample_weights(weights).positions);
}

INSTANTIATE_TEST_SUITE_P(Families, StillRegionsTest, ::testing::ValuesIn(mesh_families()),
                         param_name<MeshFamily>);

}  // namespace
}  // namespace shape_manifold::test
