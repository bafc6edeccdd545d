#pragma once
/// @file shape_manifold.h
/// The shape manifold of a set of keyframes (paper sections 3 and 4): their features, a 2D layout,
/// the Delaunay control mesh over it, the interpolating Loop surface in shape space and its 2D
/// domain; any domain point is a shape sum_j c_j F_j, reconstructed into a mesh.

#include "shape_manifold/bspline_path.h"
#include "shape_manifold/control_mesh.h"
#include "shape_manifold/keyframe_sequence.h"
#include "shape_manifold/loop_surface.h"
#include "shape_manifold/mesh_reconstruction.h"
#include "shape_manifold/shape_domain.h"
#include "shape_manifold/shape_layout.h"

#include <Eigen/Core>

#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace shape_manifold {
namespace detail {
class FeatureBlend;
class PieceAnchors;
class SeamWeld;
class StillRegions;
}

/// Settings of a shape manifold.
struct ShapeManifoldOptions {
  /// How keyframes are laid out in 2D (LLE with k = ceil(n/2) by default, paper 4.1 and 5.2).
  LayoutOptions layout;
  /// Where the domain over a computed layout folds or nearly folds (ShapeDomain::least_area_ratio()
  /// below kNearlyFoldedAreaRatio), move its points towards relax_layout()'s drawing of the control
  /// mesh, by the least of 1/4, 1/2, 3/4 or all of the way that clears it (a layout whose domain does
  /// neither stays as the paper draws it); false keeps the raw layout always.
  /// Caller-given points are always used as given.
  bool relax_layout = true;
  /// Exact interpolation of the keyframes (default) or the paper's progressive iteration.
  LoopSurfaceOptions surface;
  /// Reconstruction of sampled frames (sample()); preview() always uses fast mode.
  ReconstructionOptions reconstruction;
  /// Tessellation rate of each control face for locating points in the domain and for drawing it.
  int domain_tessellation = 16;
  /// Hold the vertices that no keyframe moves (within 1e-3 of their mean edge length of keyframe 0's
  /// position in every keyframe: what no shape key touches) exactly where the keyframes have them in
  /// every frame, the rest of their piece following smoothly; on a KeyframeSequence's frames, what the
  /// segment's two keys agree on in the same sense. False leaves them to the reconstruction, which
  /// sways them a little where the moving parts' blends are not realisable.
  bool hold_still_vertices = true;
  /// Carry each piece that sits next to a larger one (eyelash cards on a face, eyes in their sockets)
  /// with the larger piece's surface there: the rigid motion of its nearest vertices of larger pieces
  /// from the vertex blend to the frame; a piece held as a whole (hold_still_vertices) follows only the
  /// part of that surface the keys leave where it is too. False places every piece on the keyframes on its own, which
  /// puts a small piece where the vertex blend does while the surface next to it is rebuilt from
  /// lengths and angles, so that between keys it sinks into or floats off that surface.
  bool carry_small_pieces = true;
};

/// Keyframes -> manifold -> frames. Everything after construction is linear in the keyframes: a
/// domain point yields n weights c (sum 1), its shape is sum_j c_j F_j and its placement reference
/// is sum_j c_j X_j (the vertex-space blend).
class ShapeManifold {
 public:
  /// @param topology connectivity shared by every keyframe.
  /// @param keyframes n x 3#V, row j the #V x 3 positions of keyframe j flattened row-major, n >= 3.
  /// @param keyframe_points n x 2 positions of the keyframes in the domain, overriding the computed
  ///        layout (artists drag keyframes), or empty to compute the layout. A row of two NaN keeps
  ///        that keyframe's computed point (relaxed as options.relax_layout says) beside the given ones.
  /// @throws std::invalid_argument for fewer than 3 keyframes, wrong sizes, keyframe coordinates that
  ///         are NaN, infinite or too large (see require_computable(); the message names the keyframes
  ///         row), a keyframe_points row with one NaN, keyframes of identical shape, or a layout whose
  ///         points coincide or lie on a line.
  ShapeManifold(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes,
                const ShapeManifoldOptions& options = {}, const Points2& keyframe_points = Points2(0, 2));
  ~ShapeManifold();
  ShapeManifold(const ShapeManifold&) = delete;
  ShapeManifold& operator=(const ShapeManifold&) = delete;

  /// Number of keyframes n.
  int keyframe_count() const { return static_cast<int>(keyframes_.rows()); }
  /// n x 2#E keyframe features (angles unwrapped across keyframes, then lengths) over the edges of
  /// welded_topology().
  const RowMatrix& features() const { return features_; }
  /// n x 3#V keyframe positions, as given.
  const RowMatrix& keyframes() const;
  /// n x 2 keyframe positions in the domain (computed, relaxed where its domain folded, or given).
  const Points2& keyframe_points() const { return keyframe_points_; }
  /// #T x 3 Delaunay control mesh over the keyframe points.
  const Triangles& control_triangles() const { return surface_->triangles(); }
  /// The Loop surface over the control mesh, as weights over keyframes.
  const LoopSurface& surface() const { return *surface_; }
  /// The 2D domain: outline, tessellation, point location.
  const ShapeDomain& domain() const { return *domain_; }
  /// The connectivity of the keyframes, as given: every frame has its #V vertices.
  const MeshTopology& topology() const;
  /// The connectivity the manifold works on: topology() with the vertices that coincide in every keyframe
  /// along seams joined. A mesh cut open along its UV seams or hard edges (as glTF imports and game exports
  /// store it) has copies of a vertex there, and a cancelled extrusion leaves doubled vertices on edges of
  /// no length; rebuilt from lengths and angles piece by piece, the pieces would part along the cuts
  /// between keys, and an edge of no length has no direction to rebuild. So vertices within 1e-4 of the
  /// mean edge length of each other in every keyframe are joined where two boundary edges become one edge
  /// of two triangles that run it opposite ways (of several such edges lying on each other, as on the two
  /// sides of a double-sided card cut into quads, those whose triangles face alike), and where an edge has
  /// no length (its triangles, without area, drop out). Other vertices that lie on each other in every
  /// keyframe are put at their mean in each frame. Each copy then gets its welded vertex's position plus
  /// the blend of its own offsets from it in the keyframes, so keyframes stay exact. topology() itself
  /// where nothing is joined.
  const MeshTopology& welded_topology() const { return reconstructor_.topology(); }
  /// Number of vertices that lie on another in every keyframe and move as one with it, joined or put at
  /// their mean (0: none).
  int seam_vertex_count() const;
  /// The options in force.
  const ShapeManifoldOptions& options() const { return options_; }
  /// Changes the reconstruction options of sample() and preview() (preview stays in fast mode) without
  /// rebuilding anything: the factorisations' analyses are kept, the warm starts forgotten. Not to be
  /// called while another thread samples or previews.
  /// @throws std::invalid_argument as the ReconstructionOptions checks of the constructor do.
  void set_reconstruction_options(const ReconstructionOptions& options);

  /// n weights (sum 1) over the keyframes of the domain point nearest to `point` (points outside
  /// the domain snap to its outline); the keyframe's own point gives exactly that keyframe.
  Eigen::VectorXd weights_at(const Eigen::Vector2d& point) const;
  /// 2#E features sum_j c_j F_j for n weights (the edges of welded_topology()). A blend with negative weights (outside the keyframes'
  /// convex hull, as an interpolating surface or sequence has next to a keyframe) can flip a triangle
  /// that is thin in the keyframes: its lengths break a triangle inequality, which no mesh has. Such a
  /// triangle's edges (lengths and angles) are pulled towards the convex blend of the keyframes of
  /// positive weight, just far enough that each of its tangent lengths (semi-perimeter minus a side)
  /// keeps half of that blend's; so no edge falls below half of its shortest keyframe length. The
  /// pull is continuous in the weights and zero wherever the triangle keeps that margin; convex blends
  /// (keyframes included) are never changed. @throws std::invalid_argument on a wrong size, a
  /// non-finite weight or weights that do not sum to 1.
  Eigen::VectorXd features_for(const Eigen::Ref<const Eigen::VectorXd>& weights) const;
  /// #V x 3 vertex-space blend sum_j c_j X_j for n weights. @throws std::invalid_argument on a wrong size,
  /// a non-finite weight or weights that do not sum to 1.
  Points reference_for(const Eigen::Ref<const Eigen::VectorXd>& weights) const;

  /// The shape at a domain point, in fast mode, warm-started from the previous preview: for live
  /// display under a moving cursor. Calls from several threads at once run one after another.
  ReconstructionResult preview(const Eigen::Vector2d& point);
  /// The shape of n weights over the keyframes, as preview() (a KeyframeSequence's frames: preview_sequence()).
  /// @throws std::invalid_argument on a wrong size, a non-finite weight or weights that do not sum to 1.
  ReconstructionResult preview_weights(const Eigen::Ref<const Eigen::VectorXd>& weights);

  /// The shape at parameter s of a keys-in-order `sequence` (whose keyframe_count() must be n), as
  /// preview(): the sequence's blend() of the keyframes' lengths and angles, and of their positions for
  /// the placement, so that what two consecutive keys agree on stays still between them; each piece
  /// placed by the sequence's blend of its fits onto the keys, and what the segment's two keys agree on
  /// held where they have it (hold_still_vertices); triangles kept inside their inequalities as
  /// features_for() keeps them.
  /// @throws std::invalid_argument on a sequence over another number of keyframes or s outside it.
  ReconstructionResult preview_sequence(const KeyframeSequence& sequence, double parameter);

  /// Frames at m domain points (m x 2), reconstructed with the options' mode on `threads` threads
  /// (0: all hardware threads), each thread warm-starting along its run of frames; `cancellation`
  /// (null: none), requested from another thread, stops them within a frame or an accurate iteration.
  /// @returns positions m x 3#V (row f: frame f's #V x 3 flattened) and a report per frame.
  /// @throws Cancelled once cancellation is requested.
  SequenceResult sample(const Eigen::Ref<const Points2>& points, int threads = 0,
                        const Cancellation* cancellation = nullptr) const;
  /// Frames of m x n weights over the keyframes (row f: frame f's weights, each summing to 1), as
  /// sample(): shapes sum_j c_j F_j placed on sum_j c_j X_j (a KeyframeSequence's frames:
  /// sample_sequence(), which keeps still what two consecutive keys agree on).
  /// @throws std::invalid_argument on a wrong number of columns, a non-finite weight or a row that
  /// does not sum to 1 (to 1e-6 of the sum of its magnitudes).
  SequenceResult sample_weights(const Eigen::Ref<const RowMatrix>& weights, int threads = 0,
                                const Cancellation* cancellation = nullptr) const;
  /// Frames of a keys-in-order `sequence` at its `parameters`, each as preview_sequence() blends it, as
  /// sample() reconstructs them. @throws std::invalid_argument as preview_sequence().
  SequenceResult sample_sequence(const KeyframeSequence& sequence, const std::vector<double>& parameters,
                                 int threads = 0, const Cancellation* cancellation = nullptr) const;

  /// n x n Gram matrix G = F~ F~^T of the keyframes' shape_change_features() (layout features, the pieces'
  /// placement and the whole mesh's rigid motion, centred on their mean): sqrt(d^T G d) is the shape change
  /// of a step d of the weights, in the units of the layout features (radians, lengths over their mean).
  const Eigen::MatrixXd& shape_metric() const { return shape_metric_; }
  /// `sequence` (over n keyframes) with each key's velocity evened out by the keyframes' motion,
  /// KeyframeSequence::with_even_speed() under the Gram matrix of their vertex positions (so sqrt(d^T G d)
  /// is how far the vertices of the weights' vertex blend move in a step d, in the mesh's units): where
  /// the sequence turns at a key (a cycle's keys), its motion would otherwise slow there and rush
  /// between; a sequence of distinct poses, which should ease through them, then rushes through its keys
  /// (the command line's --even-speed). @throws std::invalid_argument on a sequence over another number
  /// of keyframes.
  KeyframeSequence even_speed(const KeyframeSequence& sequence) const;
  /// `count` parameters of `sequence` (whose keyframe_count() must be n) in equal steps of s
  /// (Parameter), of the drawn domain curve sum_j c_j p_j (ArcLength) or of shape change (ShapeChange).
  /// @throws std::invalid_argument on a sequence over another number of keyframes or count < 1.
  std::vector<double> sequence_parameters(const KeyframeSequence& sequence, int count, PathSpacing spacing) const;
  /// `count` parameters of a domain path as InterpolatingSpline::sample_parameters(), and also by
  /// ShapeChange: equal steps of the shape change of the weights along it (measured over 64 chords
  /// per segment). @throws std::invalid_argument as InterpolatingSpline::sample_parameters().
  std::vector<double> path_parameters(const InterpolatingSpline& path, int count, PathSpacing spacing) const;

 private:
  // place_on_keyframes() of a frame of these weights, then its still vertices held on vertex_blend. A
  // sequence's frame at `parameter` is placed by the sequence's blend of the pieces' fits onto the keys
  // instead (KeyframeSequence::blend), and what its segment's two keys agree on is held, so that a part
  // or a piece two consecutive keys agree on stays still.
  void place(Eigen::Ref<Points> positions, const Eigen::Ref<const Eigen::VectorXd>& weights,
             const Eigen::Ref<const Points>& vertex_blend, const KeyframeSequence* sequence = nullptr,
             double parameter = 0.0) const;

  // The vertex blend sum_j c_j X_j of welded_topology()'s vertices.
  Points vertex_blend(const Eigen::Ref<const Eigen::VectorXd>& weights) const;

  // What the two keys of a sequence's segment at s agree on (StillRegions of those two keyframes),
  // built once per pair of keys; null with hold_still_vertices off.
  std::shared_ptr<const detail::StillRegions> segment_still(const KeyframeSequence& sequence, double parameter) const;

  // A sequence's 2#E blended features and 3#V blended positions at s.
  std::pair<Eigen::VectorXd, Eigen::VectorXd> sequence_blend(const KeyframeSequence& sequence, double parameter) const;
  // Frames of these m features and references (rows), reconstructed and placed by their weights' rows,
  // or, given a sequence, as its frames at `parameters`.
  SequenceResult solve_frames(const RowMatrix& weights, const RowMatrix& features, const RowMatrix& references,
                              int threads, const Cancellation* cancellation, const KeyframeSequence* sequence = nullptr,
                              const std::vector<double>& parameters = {}) const;

  std::unique_ptr<const detail::SeamWeld> weld_;      // the seams closed, or null (none)
  RowMatrix keyframes_;                               // of welded_topology()
  RowMatrix features_;
  std::unique_ptr<const detail::FeatureBlend> blend_;  // sum_j c_j F_j with lengths every triangle can take
  std::unique_ptr<const detail::StillRegions> still_;  // what no keyframe moves, or null (hold_still_vertices off)
  std::unique_ptr<detail::PieceAnchors> anchors_;      // small pieces' anchors, or null (none, or carry_small_pieces off)
  mutable std::mutex segment_still_mutex_;            // guards segment_still_
  mutable std::map<std::pair<int, int>, std::shared_ptr<const detail::StillRegions>> segment_still_;  // by key pair
  Points2 keyframe_points_;
  Eigen::MatrixXd shape_metric_;
  Eigen::MatrixXd motion_metric_;  // n x n Gram matrix of the keyframes' vertex positions (even_speed())
  ShapeManifoldOptions options_;
  std::unique_ptr<LoopSurface> surface_;
  std::unique_ptr<ShapeDomain> domain_;
  Reconstructor reconstructor_;          // options' mode, prototype of sample()'s threads
  Reconstructor preview_reconstructor_;  // fast mode, keeps the preview's warm state
};

/// Features of keyframes scaled for the layout: angles as they are (radians), lengths divided by
/// their mean over all keyframes, so that the layout does not depend on the model's size or units.
/// @param features n x 2#E.
RowMatrix layout_features(const Eigen::Ref<const RowMatrix>& features);

/// layout_features(features) followed by columns that tell keyframes apart by how the mesh's
/// connected pieces sit relative to each other, which lengths and angles do not see (an eyeball turned
/// in its socket, teeth carried by a jaw): for each piece but the largest, its rigid motion from
/// keyframe 0 to keyframe j relative to the largest piece's, as the 9 entries of R - I over sqrt(2)
/// (norm 2 sin(angle / 2): the angle in radians for small turns, continuous through half a turn) and the
/// 3 of the displacement of its centroid over the mean edge length, times the square root of the piece's
/// edge count (so that it weighs as much as its edges changing by as much would); for each vertex on no
/// face, its displacement against the largest piece over the mean edge length (3 columns). A mesh of one
/// piece and no such vertex gets no more columns. What ShapeManifold lays out (shape change is measured in
/// these and the whole mesh's own motion: shape_change_features()).
/// @param keyframes n x 3#V positions; @param features n x 2#E, their pose_features().
/// @throws std::invalid_argument if the sizes disagree with the topology.
RowMatrix layout_features(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes,
                          const Eigen::Ref<const RowMatrix>& features);

/// layout_features(topology, keyframes, features) followed by 12 columns of the largest piece's own rigid
/// motion from keyframe 0 to keyframe j, as layout_features() gives the other pieces' relative to it: what
/// the frames show of a turn or a move of the whole mesh, which lengths and angles do not see (a body
/// turning between two keys of the same shape). What ShapeManifold measures shape change in (shape_metric(),
/// PathSpacing::ShapeChange), so that frames spaced by it do not jump through such a turn; the layout
/// leaves it out, since where a keyframe stands is no part of its pose. A mesh without faces gets no more
/// columns. @throws std::invalid_argument as layout_features().
RowMatrix shape_change_features(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes,
                                const Eigen::Ref<const RowMatrix>& features);

}  // namespace shape_manifold
