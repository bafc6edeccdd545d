#include "shape_manifold/shape_manifold.h"

#include "core/blended_placement.h"
#include "manifold/feature_blend.h"
#include "manifold/piece_anchors.h"
#include "manifold/seam_weld.h"
#include "manifold/still_regions.h"

#include "shape_manifold/layout_relaxation.h"
#include "shape_manifold/rigid_alignment.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>
#include <stdexcept>
#include <string>

namespace shape_manifold {
namespace {

ReconstructionOptions fast_mode(ReconstructionOptions options) {
  options.mode = ReconstructionMode::Fast;
  return options;
}

// Largest |sum - 1| of blend weights, relative to the sum of their magnitudes (at least 1).
constexpr double kWeightSumTolerance = 1e-6;

const MeshTopology& checked(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes) {
  if (keyframes.rows() < 3) {
    throw std::invalid_argument("a shape manifold needs at least 3 keyframes, got " + std::to_string(keyframes.rows()));
  }
  if (keyframes.cols() != 3 * static_cast<Eigen::Index>(topology.vertex_count())) {
    throw std::invalid_argument("each keyframe must hold 3 x " + std::to_string(topology.vertex_count()) +
                                " coordinates, got " + std::to_string(keyframes.cols()));
  }
  require_computable(keyframes, "keyframes");
  return topology;
}

/// Throws std::invalid_argument unless `weights` (named `what` in the message) holds one finite weight
/// per keyframe summing to 1: other sums would scale the blended lengths and positions.
/// Throws std::invalid_argument unless `sequence` runs over `keyframes` keyframes.
void require_sequence_over(const KeyframeSequence& sequence, int keyframes) {
  if (sequence.keyframe_count() != keyframes) {
    throw std::invalid_argument("the sequence runs over " + std::to_string(sequence.keyframe_count()) +
                                " keyframes, the manifold has " + std::to_string(keyframes));
  }
}

void check_weights(const Eigen::Ref<const Eigen::VectorXd>& weights, int keyframes, const std::string& what) {
  if (!weights.allFinite()) throw std::invalid_argument(what + " hold a NaN or infinite value");
  if (weights.size() != keyframes) {
    throw std::invalid_argument("need one weight per keyframe (" + std::to_string(keyframes) + "), got " +
                                std::to_string(weights.size()));
  }
  const double sum = weights.sum();
  if (!(std::abs(sum - 1.0) <= kWeightSumTolerance * std::max(1.0, weights.cwiseAbs().sum()))) {
    throw std::invalid_argument(what + " sum to " + std::to_string(sum) + "; blend weights over the keyframes must sum to 1");
  }
}

/// The domain over `points`, or null where it folds or nearly folds (least_area_ratio() below
/// kNearlyFoldedAreaRatio) or has a flipped or degenerate control triangle (which ShapeDomain refuses).
std::unique_ptr<ShapeDomain> unfolded_domain(const LoopSurface& surface, const Points2& points, int tessellation) {
  try {
    auto domain = std::make_unique<ShapeDomain>(surface, points, tessellation);
    if (domain->least_area_ratio() >= kNearlyFoldedAreaRatio) return domain;
  } catch (const std::invalid_argument&) {
  }
  return nullptr;
}

/// The domain over (1 - a) layout + a relax_layout(layout) for the smallest a in {0, 1/4, 1/2, 3/4, 1}
/// whose domain neither folds nor nearly folds: the paper's drawing where it works, the least departure
/// from it where not. An in-between drawing may flip a control triangle (ShapeDomain refuses it): the next a is tried.
std::unique_ptr<ShapeDomain> least_relaxed_domain(const LoopSurface& surface, const Points2& layout, int tessellation) {
  if (auto domain = unfolded_domain(surface, layout, tessellation)) return domain;
  const Points2 relaxed = relax_layout(layout, surface.triangles());  // only where the paper's drawing folds
  constexpr int kSteps = 4;
  for (int step = 1; step < kSteps; ++step) {
    const double amount = static_cast<double>(step) / kSteps;
    if (auto domain = unfolded_domain(surface, (1.0 - amount) * layout + amount * relaxed, tessellation)) return domain;
  }
  return std::make_unique<ShapeDomain>(surface, relaxed, tessellation);
}

/// Per keyframe, whether `points` (empty, or n x 2) gives its domain point: a row of two NaN leaves it to
/// the computed layout. Throws std::invalid_argument on a row with one NaN or a coordinate that is
/// infinite or too large (require_computable()).
std::vector<char> given_rows(const Points2& points, int n) {
  std::vector<char> given(n, 0);
  if (points.rows() == 0) return given;
  Points2 checked = points;
  for (int j = 0; j < n; ++j) {
    const bool x_missing = std::isnan(points(j, 0)), y_missing = std::isnan(points(j, 1));
    if (x_missing != y_missing) {
      throw std::invalid_argument("keyframe_points row " + std::to_string(j) +
                                  " holds one NaN: give both coordinates, or NaN for both to have the point computed");
    }
    given[j] = !x_missing;
    if (!given[j]) checked.row(j).setZero();
  }
  require_computable(checked, "keyframe_points");
  return given;
}

/// Closest distance of two keyframe points, relative to the larger side of their bounding box, that a
/// control mesh takes: below it (one point dragged onto another, given in single precision) its triangles
/// are slivers that no domain point can be located in reliably.
constexpr double kSmallestRelativeSpacing = 1e-6;

/// Throws std::invalid_argument naming the first pair of keyframe points (n x 2) closer than
/// kSmallestRelativeSpacing.
void require_apart(const Points2& points) {
  const double spread = (points.colwise().maxCoeff() - points.colwise().minCoeff()).maxCoeff();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < points.rows(); ++j) {
      const double distance = (points.row(i) - points.row(j)).norm();
      if (distance <= kSmallestRelativeSpacing * spread) {
        std::ostringstream message;
        message << "keyframes " << i << " and " << j << " get domain points " << (spread > 0.0 ? distance / spread : 0.0)
                << " of the layout's size apart, too close for a control mesh: move one of them";
        throw std::invalid_argument(message.str());
      }
    }
  }
}

/// n x n Gram matrix of the rows of `features` about their mean.
Eigen::MatrixXd gram_matrix(const RowMatrix& features) {
  const RowMatrix centred = features.rowwise() - features.colwise().mean();
  return centred * centred.transpose();
}

// Chords per segment over which path_parameters() measures shape change.
constexpr int kShapeChangeResolution = 64;

// still_ratio of a sequence's vertex-space blend (KeyframeSequence::blend), the reference its frames are
// placed on and lean towards: where a local key's change fades out across the mesh (a face rig's keys),
// the velocity a vertex keeps at a key then rises with its change over more of the falloff than at the
// default ratio, where it rose within the first few rings and creased the frames along a line there. A
// ratio as high as the falloff wants (0.3) slows many vertices of a whole expression at the key by
// different shares, and closed lips, a few sliver widths apart, then cross each other: shards. This is
// the compromise between the two (test_local_key_falloff.py, test_face_keys_in_order.py). Lengths and
// angles keep the default, as their reconstruction spreads such a line out and a higher ratio would
// slow captured motion's features at keys.
constexpr double kVertexStillRatio = 0.03;

}  // namespace

RowMatrix layout_features(const Eigen::Ref<const RowMatrix>& features) {
  const Eigen::Index E = features.cols() / 2;
  RowMatrix scaled = features;
  const double mean_length = features.rightCols(E).cwiseAbs().mean();
  if (mean_length > 0.0) scaled.rightCols(E) /= mean_length;
  return scaled;
}

namespace {

// The largest piece of the topology (most vertices; the first of equals), -1 for a mesh without faces;
// rows gets each piece's vertices, loose the vertices on no face.
int largest_piece(const MeshTopology& topology, std::vector<std::vector<int>>& rows, std::vector<int>& loose) {
  rows = piece_vertices(topology, &loose);
  if (rows.empty()) return -1;
  return static_cast<int>(std::max_element(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
                            return a.size() < b.size();
                          }) - rows.begin());
}

}  // namespace

namespace {

Eigen::Vector3d centroid(const Eigen::Ref<const Points>& pose, const std::vector<int>& vertices) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int v : vertices) sum += pose.row(v).transpose();
  return sum / static_cast<double>(vertices.size());
}

// The 12 columns of a piece's rigid `motion` from keyframe 0 to keyframe j, whose centroid goes from
// `start` to `end`, seen from `frame` (the largest piece's motion; the identity for the largest piece
// itself): the turn as R - I over sqrt(2) (|.| = 2 sin(angle / 2), the angle for small turns), continuous
// through half a turn, where a rotation vector jumps, and the centroid's displacement over `unit`, all
// times `weight`.
Eigen::Matrix<double, 1, 12> motion_columns(const RigidMotion& frame, const RigidMotion& motion, const Eigen::Vector3d& start,
                                            const Eigen::Vector3d& end, double weight, double unit) {
  const Eigen::Matrix3d turn = frame.rotation.transpose() * motion.rotation - Eigen::Matrix3d::Identity();
  const Eigen::Vector3d moved = frame.rotation.transpose() * (end - frame.translation) - start;
  Eigen::Matrix<double, 1, 12> columns;
  columns << weight / std::sqrt(2.0) * turn.reshaped<Eigen::RowMajor>().transpose(), weight / unit * moved.transpose();
  return columns;
}

// The keyframes' sizes checked against the topology (layout_features() and shape_change_features()).
void require_keyframe_sizes(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes,
                            const Eigen::Ref<const RowMatrix>& features, const char* caller) {
  const Eigen::Index V = topology.vertex_count(), E = topology.edge_count();
  if (keyframes.cols() != 3 * V || features.rows() != keyframes.rows() || features.cols() != 2 * E) {
    throw std::invalid_argument(std::string(caller) + ": need n x " + std::to_string(3 * V) + " keyframes and n x " +
                                std::to_string(2 * E) + " features of the same n keyframes");
  }
}

// Edges of each piece of rows (piece_vertices() order).
std::vector<int> piece_edge_counts(const MeshTopology& topology, std::size_t pieces) {
  std::vector<int> counts(pieces, 0);
  for (Eigen::Index e = 0; e < topology.edge_count(); ++e) {
    ++counts[static_cast<std::size_t>(topology.vertex_piece()[topology.edges()(e, 0)])];
  }
  return counts;
}

double mean_target_length(const Eigen::Ref<const RowMatrix>& features) {
  const double mean_length = features.rightCols(features.cols() / 2).cwiseAbs().mean();
  return mean_length > 0.0 ? mean_length : 1.0;
}

}  // namespace

RowMatrix layout_features(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes,
                          const Eigen::Ref<const RowMatrix>& features) {
  require_keyframe_sizes(topology, keyframes, features, "layout_features");
  const Eigen::Index n = keyframes.rows(), V = topology.vertex_count();
  std::vector<std::vector<int>> rows;
  std::vector<int> loose;
  const int base = largest_piece(topology, rows, loose);
  RowMatrix scaled = layout_features(features);
  if (base < 0 || (rows.size() < 2 && loose.empty())) return scaled;
  const std::vector<int> piece_edges = piece_edge_counts(topology, rows.size());
  const double unit = mean_target_length(features);
  auto pose = [&](Eigen::Index j) { return Eigen::Map<const Points>(keyframes.row(j).data(), V, 3); };
  const Eigen::VectorXd unweighted;
  RowMatrix placement = RowMatrix::Zero(n, 12 * static_cast<Eigen::Index>(rows.size() - 1) + 3 * static_cast<Eigen::Index>(loose.size()));
  for (Eigen::Index j = 1; j < n; ++j) {
    const RigidMotion base_motion = fit_rigid_motion(pose(0), pose(j), unweighted, rows[static_cast<std::size_t>(base)]);
    Eigen::Index column = 0;
    for (std::size_t p = 0; p < rows.size(); ++p) {
      if (static_cast<int>(p) == base) continue;
      const RigidMotion motion = fit_rigid_motion(pose(0), pose(j), unweighted, rows[p]);
      placement.row(j).segment<12>(column) = motion_columns(base_motion, motion, centroid(pose(0), rows[p]), centroid(pose(j), rows[p]),
                                                            std::sqrt(static_cast<double>(piece_edges[p])), unit);
      column += 12;
    }
    for (int v : loose) {
      const Eigen::Vector3d moved = base_motion.rotation.transpose() * (pose(j).row(v).transpose() - base_motion.translation) -
                                    pose(0).row(v).transpose();
      placement.row(j).segment<3>(column) = moved.transpose() / unit;
      column += 3;
    }
  }
  RowMatrix combined(n, scaled.cols() + placement.cols());
  combined << scaled, placement;
  return combined;
}

namespace {

// The 12 columns shape_change_features() appends to the layout features: the largest piece's own rigid
// motion from keyframe 0 to each keyframe (n x 0 for a mesh without faces).
RowMatrix whole_motion_columns(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes,
                               const Eigen::Ref<const RowMatrix>& features) {
  std::vector<std::vector<int>> rows;
  std::vector<int> loose;
  const int base = largest_piece(topology, rows, loose);
  const Eigen::Index n = keyframes.rows(), V = topology.vertex_count();
  if (base < 0) return RowMatrix::Zero(n, 0);
  const std::vector<int>& vertices = rows[static_cast<std::size_t>(base)];
  const double weight = std::sqrt(static_cast<double>(piece_edge_counts(topology, rows.size())[static_cast<std::size_t>(base)]));
  const double unit = mean_target_length(features);
  auto pose = [&](Eigen::Index j) { return Eigen::Map<const Points>(keyframes.row(j).data(), V, 3); };
  RowMatrix columns = RowMatrix::Zero(n, 12);
  for (Eigen::Index j = 1; j < n; ++j) {
    const RigidMotion motion = fit_rigid_motion(pose(0), pose(j), Eigen::VectorXd(), vertices);
    columns.row(j) = motion_columns(RigidMotion(), motion, centroid(pose(0), vertices), centroid(pose(j), vertices), weight, unit);
  }
  return columns;
}

}  // namespace

RowMatrix shape_change_features(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes,
                                const Eigen::Ref<const RowMatrix>& features) {
  require_keyframe_sizes(topology, keyframes, features, "shape_change_features");
  const RowMatrix layout = layout_features(topology, keyframes, features);
  const RowMatrix motion = whole_motion_columns(topology, keyframes, features);
  RowMatrix combined(layout.rows(), layout.cols() + motion.cols());
  combined << layout, motion;
  return combined;
}

ShapeManifold::ShapeManifold(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes,
                             const ShapeManifoldOptions& options, const Points2& keyframe_points)
    : weld_(detail::SeamWeld::find(checked(topology, keyframes), keyframes)),
      keyframes_(weld_ ? weld_->keyframes() : RowMatrix(keyframes)),
      features_(pose_features(weld_ ? weld_->topology() : topology, keyframes_)),
      options_(options),
      reconstructor_(weld_ ? weld_->topology() : topology, options.reconstruction),
      preview_reconstructor_(reconstructor_.with_options(fast_mode(options.reconstruction))) {
  const int n = keyframe_count();
  const MeshTopology& welded = welded_topology();
  // The Gram matrix of shape_change_features(), as the sum of its two blocks' (both centred), so that the
  // layout features are made once for the metric and the layout.
  const RowMatrix layout = layout_features(welded, keyframes_, features_);
  shape_metric_ = gram_matrix(layout) + gram_matrix(whole_motion_columns(welded, keyframes_, features_));
  motion_metric_ = gram_matrix(keyframes_);
  blend_ = std::make_unique<detail::FeatureBlend>(welded, features_);
  if (options.hold_still_vertices) still_ = std::make_unique<detail::StillRegions>(welded, keyframes_);
  if (options.carry_small_pieces) {
    anchors_ = std::make_unique<detail::PieceAnchors>(welded, keyframes_);
    if (anchors_->anchored_count() == 0) anchors_.reset();
  }
  if (keyframe_points.rows() != 0 && keyframe_points.rows() != n) {
    throw std::invalid_argument("keyframe_points must hold one 2D point per keyframe (" + std::to_string(n) +
                                "), got " + std::to_string(keyframe_points.rows()));
  }
  const std::vector<char> given = given_rows(keyframe_points, n);
  if (std::count(given.begin(), given.end(), 1) < n) {
    // Paper 4.1, eqs. (1)-(2): the computed layout; section 3 step 2: its Delaunay triangulation is the
    // control mesh; step 3 (section 4.2): the limit surface over it.
    keyframe_points_ = compute_layout(layout, options.layout);
    surface_ = std::make_unique<LoopSurface>(n, delaunay_triangulation(keyframe_points_), options.surface);
    domain_ = options.relax_layout ? least_relaxed_domain(*surface_, keyframe_points_, options.domain_tessellation)
                                   : std::make_unique<ShapeDomain>(*surface_, keyframe_points_, options.domain_tessellation);
    keyframe_points_ = domain_->keyframe_points();
    if (std::count(given.begin(), given.end(), 1) == 0) return;
  } else {
    keyframe_points_ = keyframe_points;
  }
  // Caller-given points replace the computed ones and are used as given.
  for (int j = 0; j < n; ++j) {
    if (given[j]) keyframe_points_.row(j) = keyframe_points.row(j);
  }
  require_apart(keyframe_points_);
  surface_ = std::make_unique<LoopSurface>(n, delaunay_triangulation(keyframe_points_), options.surface);
  domain_ = std::make_unique<ShapeDomain>(*surface_, keyframe_points_, options.domain_tessellation);
}

void ShapeManifold::set_reconstruction_options(const ReconstructionOptions& options) {
  Reconstructor sampled = reconstructor_.with_options(options);
  Reconstructor previewed = reconstructor_.with_options(fast_mode(options));
  reconstructor_ = std::move(sampled);
  preview_reconstructor_ = std::move(previewed);
  options_.reconstruction = options;
}

ShapeManifold::~ShapeManifold() = default;

const RowMatrix& ShapeManifold::keyframes() const { return weld_ ? weld_->input_keyframes() : keyframes_; }

const MeshTopology& ShapeManifold::topology() const { return weld_ ? weld_->input_topology() : reconstructor_.topology(); }

int ShapeManifold::seam_vertex_count() const { return weld_ ? weld_->joined_count() : 0; }

Eigen::VectorXd ShapeManifold::weights_at(const Eigen::Vector2d& point) const {
  if (!point.allFinite()) throw std::invalid_argument("domain point holds a NaN or infinite coordinate");
  return domain_->weights_at(point);
}

Eigen::VectorXd ShapeManifold::features_for(const Eigen::Ref<const Eigen::VectorXd>& weights) const {
  check_weights(weights, keyframe_count(), "weights");
  return blend_->blend(weights);
}

Points ShapeManifold::reference_for(const Eigen::Ref<const Eigen::VectorXd>& weights) const {
  check_weights(weights, keyframe_count(), "weights");
  return weld_ ? weld_->expand(vertex_blend(weights), weights) : vertex_blend(weights);
}

Points ShapeManifold::vertex_blend(const Eigen::Ref<const Eigen::VectorXd>& weights) const {
  const Eigen::RowVectorXd blend = weights.transpose() * keyframes_;
  return Eigen::Map<const Points>(blend.data(), keyframes_.cols() / 3, 3);
}

ReconstructionResult ShapeManifold::preview(const Eigen::Vector2d& point) { return preview_weights(weights_at(point)); }

ReconstructionResult ShapeManifold::preview_weights(const Eigen::Ref<const Eigen::VectorXd>& weights) {
  check_weights(weights, keyframe_count(), "weights");
  const Points reference = vertex_blend(weights);
  ReconstructionResult result = preview_reconstructor_.reconstruct(features_for(weights), reference, true);
  place(result.positions, weights, reference);
  if (weld_) result.positions = weld_->expand(result.positions, weights);
  return result;
}

SequenceResult ShapeManifold::sample(const Eigen::Ref<const Points2>& points, int threads,
                                     const Cancellation* cancellation) const {
  require_finite(points, "path samples");
  RowMatrix weights(points.rows(), keyframe_count());
  for (Eigen::Index f = 0; f < points.rows(); ++f) weights.row(f) = weights_at(points.row(f).transpose()).transpose();
  return sample_weights(weights, threads, cancellation);
}

SequenceResult ShapeManifold::sample_weights(const Eigen::Ref<const RowMatrix>& weights, int threads,
                                             const Cancellation* cancellation) const {
  if (weights.rows() == 0) return SequenceResult{RowMatrix(0, keyframes().cols()), {}};  // no frames, as sample() of no points
  if (weights.cols() != keyframe_count()) {
    throw std::invalid_argument("need one weight per keyframe (" + std::to_string(keyframe_count()) + ") in each row, got " +
                                std::to_string(weights.cols()));
  }
  require_finite(weights, "weights");
  for (Eigen::Index f = 0; f < weights.rows(); ++f) check_weights(weights.row(f).transpose(), keyframe_count(), "weights of row " + std::to_string(f));
  return solve_frames(weights, blend_->blend_rows(weights), weights * keyframes_, threads, cancellation);
}

ReconstructionResult ShapeManifold::preview_sequence(const KeyframeSequence& sequence, double parameter) {
  auto [features, reference] = sequence_blend(sequence, parameter);
  const Eigen::Map<const Points> placed_on(reference.data(), reference.size() / 3, 3);
  ReconstructionResult result = preview_reconstructor_.reconstruct(features, placed_on, true);
  const Eigen::VectorXd weights = sequence.weights(parameter);
  place(result.positions, weights, placed_on, &sequence, parameter);
  if (weld_) result.positions = weld_->expand(result.positions, weights);
  return result;
}

SequenceResult ShapeManifold::sample_sequence(const KeyframeSequence& sequence, const std::vector<double>& parameters,
                                              int threads, const Cancellation* cancellation) const {
  require_sequence_over(sequence, keyframe_count());
  const Eigen::Index m = static_cast<Eigen::Index>(parameters.size());
  RowMatrix weights(m, keyframe_count()), features(m, features_.cols()), references(m, keyframes_.cols());
  for (Eigen::Index f = 0; f < m; ++f) {
    auto [blended, reference] = sequence_blend(sequence, parameters[f]);
    weights.row(f) = sequence.weights(parameters[f]).transpose();
    features.row(f) = blended.transpose();
    references.row(f) = reference.transpose();
  }
  return solve_frames(weights, features, references, threads, cancellation, &sequence, parameters);
}

std::pair<Eigen::VectorXd, Eigen::VectorXd> ShapeManifold::sequence_blend(const KeyframeSequence& sequence,
                                                                           double parameter) const {
  require_sequence_over(sequence, keyframe_count());
  const Eigen::VectorXd weights = sequence.weights(parameter);
  return {blend_->blend_towards(weights, sequence.blend(parameter, features_)),
          sequence.blend(parameter, keyframes_, 3, kVertexStillRatio)};
}

SequenceResult ShapeManifold::solve_frames(const RowMatrix& weights, const RowMatrix& features, const RowMatrix& references,
                                           int threads, const Cancellation* cancellation,
                                           const KeyframeSequence* sequence, const std::vector<double>& parameters) const {
  if (weights.rows() == 0) return SequenceResult{RowMatrix(0, keyframes().cols()), {}};
  SequenceResult result = reconstruct_sequence(reconstructor_, features, references, threads, cancellation);
  const int V = reconstructor_.topology().vertex_count();
  for (Eigen::Index f = 0; f < weights.rows(); ++f) {
    Eigen::Map<Points> frame(result.positions.row(f).data(), V, 3);
    place(frame, weights.row(f).transpose(), Eigen::Map<const Points>(references.row(f).data(), V, 3), sequence,
          sequence ? parameters[static_cast<std::size_t>(f)] : 0.0);
  }
  if (weld_) result.positions = weld_->expand_rows(result.positions, weights);
  return result;
}

void ShapeManifold::place(Eigen::Ref<Points> positions, const Eigen::Ref<const Eigen::VectorXd>& weights,
                          const Eigen::Ref<const Points>& vertex_blend, const KeyframeSequence* sequence,
                          double parameter) const {
  if (sequence) {
    const std::vector<int> keys = sequence->keys_read(parameter);
    const detail::KeyBlend blend = [&](const RowMatrix& values, int group) {
      RowMatrix every_key = RowMatrix::Zero(keyframe_count(), values.cols());
      for (std::size_t i = 0; i < keys.size(); ++i) every_key.row(keys[i]) = values.row(static_cast<Eigen::Index>(i));
      return sequence->blend(parameter, every_key, group);
    };
    detail::place_on_blended_keyframes(reconstructor_.topology(), positions, keyframes_, keys, blend,
                                       options_.reconstruction.placement_weights);
  } else {
    place_on_keyframes(reconstructor_.topology(), positions, keyframes_, weights, options_.reconstruction.placement_weights);
  }
  const Points blend = vertex_blend / weights.sum();
  const std::shared_ptr<const detail::StillRegions> segment = sequence ? segment_still(*sequence, parameter) : nullptr;
  const detail::StillRegions* still = sequence ? segment.get() : still_.get();
  if (still) still->hold(positions, blend, options_.reconstruction.placement_weights);
  // After holding: a piece follows its anchors (held anchors sit on the blend, so a piece on them stays
  // there too), but for a piece the keys leave where it is while its anchors move.
  const Eigen::VectorXd none;
  if (anchors_) anchors_->carry(positions, blend, still ? still->held() : none, still ? still->still() : none);
}

std::shared_ptr<const detail::StillRegions> ShapeManifold::segment_still(const KeyframeSequence& sequence,
                                                                        double parameter) const {
  if (!still_) return nullptr;
  auto [from, to] = sequence.segment_keys(parameter);
  if (from > to) std::swap(from, to);
  const std::lock_guard<std::mutex> lock(segment_still_mutex_);
  std::shared_ptr<const detail::StillRegions>& regions = segment_still_[{from, to}];
  if (!regions) {
    RowMatrix pair(2, keyframes_.cols());
    pair << keyframes_.row(from), keyframes_.row(to);
    regions = std::make_shared<const detail::StillRegions>(reconstructor_.topology(), pair);
  }
  return regions;
}

KeyframeSequence ShapeManifold::even_speed(const KeyframeSequence& sequence) const {
  require_sequence_over(sequence, keyframe_count());
  return sequence.with_even_speed(motion_metric_);
}

std::vector<double> ShapeManifold::sequence_parameters(const KeyframeSequence& sequence, int count,
                                                       PathSpacing spacing) const {
  if (sequence.keyframe_count() != keyframe_count()) {
    throw std::invalid_argument("the sequence runs over " + std::to_string(sequence.keyframe_count()) +
                                " keyframes, the manifold has " + std::to_string(keyframe_count()));
  }
  switch (spacing) {
    case PathSpacing::Parameter: return sequence.sample_parameters(count);
    case PathSpacing::ArcLength: return sequence.sample_parameters(count, keyframe_points_ * keyframe_points_.transpose());
    case PathSpacing::ShapeChange: return sequence.sample_parameters(count, shape_metric_);
  }
  throw std::invalid_argument("unknown path spacing");
}

std::vector<double> ShapeManifold::path_parameters(const InterpolatingSpline& path, int count, PathSpacing spacing) const {
  if (spacing != PathSpacing::ShapeChange || path.segment_count() == 0) {
    return path.sample_parameters(count, spacing == PathSpacing::ShapeChange ? PathSpacing::Parameter : spacing);
  }
  std::vector<double> knots;
  for (int j = 0; j <= path.segment_count() * kShapeChangeResolution; ++j) {
    knots.push_back(static_cast<double>(j) / kShapeChangeResolution);
  }
  RowMatrix weights(static_cast<Eigen::Index>(knots.size()), keyframe_count());
  for (std::size_t j = 0; j < knots.size(); ++j) {
    weights.row(static_cast<Eigen::Index>(j)) = weights_at(path.evaluate(knots[j])).transpose();
  }
  return equal_length_parameters(knots, weights, shape_metric_, count, !path.closed());
}

}  // namespace shape_manifold
