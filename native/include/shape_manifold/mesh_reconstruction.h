#pragma once
/// @file mesh_reconstruction.h
/// Features -> mesh (paper section 4.3.2): vertex positions whose edge lengths and dihedral angles
/// match a feature vector, which may be any blend sum_j c_j F_j of keyframe features and so need not
/// be exactly realisable.
///
/// Fast mode (interactive): triangle shapes from the lengths (repaired where a blend breaks a
/// triangle inequality), one rotation per triangle from a sparse least-squares frame solve whose
/// neighbours differ by the dihedral angles (Wang, Liu and Tong 2012), and positions from a Poisson
/// solve whose matrix depends only on connectivity and is factored once, repeated with the triangles
/// that did not fit among their neighbours leaning towards the reference, as far as it is trusted, so
/// that they do not strain the rest. Rotations never blend, so parts that turn by 180 degrees or more
/// between keyframes do not collapse.
/// Accurate mode: the fast result, then Levenberg-Marquardt on the discrete-shell energy (see
/// shell_energy.h) until it converges.
/// Both place the result by a weighted rigid fit of each connected piece onto a reference the caller
/// gives, normally the vertex-space blend sum_j c_j X_j.

#include "shape_manifold/cancellation.h"
#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"
#include "shape_manifold/shell_energy.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace shape_manifold {

/// Which solver a reconstruction runs.
enum class ReconstructionMode {
  Fast,      ///< frames and Poisson solves only: for live preview
  Accurate,  ///< then Levenberg-Marquardt on the shell energy to convergence: for baking
};

/// Settings of a reconstruction.
struct ReconstructionOptions {
  /// Solver: Fast for interactive use, Accurate for final frames.
  ReconstructionMode mode = ReconstructionMode::Fast;
  /// Weight mu of bending against stretching in the shell energy (accurate mode and reported energy).
  double bending_weight = ShellEnergy::kDefaultBendingWeight;
  /// Weight kappa of the triangle-area term in the shell energy (accurate mode and reported energy):
  /// what keeps accurate mode from pressing thin triangles flat; 0 leaves lengths and angles alone.
  double area_weight = ShellEnergy::kDefaultAreaWeight;
  /// Weight rho of accurate mode's pull towards the frame's fast result (ShellEnergy::anchor(), in
  /// units of each vertex's mean edge length): where a blend's lengths and angles contradict each
  /// other, the shell energy has minima far apart, and without the pull a sequence of frames slides a
  /// part far from the fast result and jumps between those minima; with it, each frame refines its own
  /// fast result, and the motion is as even as fast mode's. 0: the shell energy alone.
  double anchor_weight = 1e-3;
  /// Most Levenberg-Marquardt iterations in accurate mode.
  int max_shell_iterations = 100;
  /// Accurate mode has converged when the model of its next step promises to lower the energy by
  /// less than this fraction of it (a test on the gradient, met at a stationary point whether or not
  /// the energy is near 0). Smaller iterates closer to the minimum, at the cost of the slow final
  /// iterations; the README's Figures say how far the default stops from it.
  double shell_tolerance = 1e-6;
  /// Thinnest triangle allowed, as height over longest side; blended lengths that break a triangle
  /// inequality (or come thinner than this) are repaired to it.
  double min_relative_height = 1e-4;
  /// Misfit at which the position solve takes a triangle halfway towards the reference's: a triangle
  /// whose sides, in the least-squares fit of all triangles, are off its own turned shape by this
  /// fraction of its size (blended features that no mesh realises) has its target moved towards the
  /// reference's triangle, as far as the reference is trusted, so that it does not strain the rest of
  /// the piece. A smaller value leans at smaller misfits; 0 turns the lean off (the plain fit). Fast
  /// mode's result, and so accurate mode's start.
  double misfit_scale = 0.03;
  /// #V non-negative weights of the rigid fit onto the reference; empty: every vertex weighs 1.
  Eigen::VectorXd placement_weights;
  /// Threads of one frame's sparse factorisations: 1, 2, or 0 for 2 where the machine has two
  /// hardware threads or more. reconstruct_sequence() gives each of several workers one.
  int threads = 0;
};

/// What a reconstruction did and how well its result fits the features.
struct ReconstructionReport {
  double energy = 0.0;                     ///< shell energy of the result against the features
  double max_relative_length_error = 0.0;  ///< max over edges of |l - L| / L
  int shell_iterations = 0;                ///< Levenberg-Marquardt iterations (accurate mode)
  int repaired_triangles = 0;              ///< triangles whose target lengths had to be repaired
  bool warm_started = false;               ///< accurate mode: started from the previous frame's result
  bool converged = true;                   ///< accurate mode: met shell_tolerance within max_shell_iterations
};

/// Positions and report of one reconstruction.
struct ReconstructionResult {
  Points positions;  ///< #V x 3, in the reference's space
  ReconstructionReport report;
};

namespace detail {
struct ReconstructionSystem;
struct ReconstructionWorkspace;
}  // namespace detail

/// Stateful reconstruction for one connectivity: factors what depends only on connectivity once,
/// analyses the sparsity of what changes per frame once, and keeps the last frame's result to
/// warm-start the accurate mode along a sequence. Copies share the factorisation
/// (cheap) and have their own warm state, so each thread of a parallel bake uses its own copy.
/// One reconstructor may also be called from several threads at once: its calls then run one after
/// another (a lock), each warm-starting from whichever call finished before it.
class Reconstructor {
 public:
  /// @throws std::invalid_argument naming the ReconstructionOptions field if placement_weights has the
  ///         wrong size or a negative entry, min_relative_height is outside (0, 0.5),
  ///         max_shell_iterations is negative, shell_tolerance, bending_weight, area_weight, anchor_weight or
  ///         misfit_scale is negative or not finite, or threads is not 0, 1 or 2.
  explicit Reconstructor(const MeshTopology& topology, ReconstructionOptions options = {});
  Reconstructor(const Reconstructor& other);
  Reconstructor& operator=(const Reconstructor& other);
  Reconstructor(Reconstructor&&) noexcept;
  Reconstructor& operator=(Reconstructor&&) noexcept;
  ~Reconstructor();

  /// Reconstructs one frame.
  /// @param features 2#E feature vector (angles, then lengths), e.g. sum_j c_j F_j.
  /// @param reference #V x 3 positions to place the result on (per piece) and to give loose vertices.
  /// @param warm_start accurate mode: start from the previous call's result when its energy for
  ///        these features, pull towards this frame's fast result included, is lower than the fast
  ///        result's (fast mode is a direct solve and needs no start).
  /// @param cancellation checked before the frame and each of accurate mode's iterations (null: none).
  /// @throws std::invalid_argument on wrong sizes, non-finite input, reference coordinates too large to
  ///         compute with (see require_computable()) or a negative target length (the message names
  ///         the edge); std::runtime_error if a solve fails; Cancelled once cancellation is requested.
  ReconstructionResult reconstruct(const Eigen::Ref<const Eigen::VectorXd>& features,
                                   const Eigen::Ref<const Points>& reference, bool warm_start = true,
                                   const Cancellation* cancellation = nullptr);

  /// A reconstructor sharing this one's factorisations but with other options (and no warm state).
  /// @throws std::invalid_argument as the constructor does.
  Reconstructor with_options(ReconstructionOptions options) const;

  /// Forgets the previous solution: the next frame starts cold.
  void reset_warm_start();

  /// The connectivity this reconstructor was built for.
  const MeshTopology& topology() const;
  /// The options in force.
  const ReconstructionOptions& options() const { return options_; }

 private:
  void check_options() const;

  std::shared_ptr<const detail::ReconstructionSystem> system_;
  std::unique_ptr<detail::ReconstructionWorkspace> workspace_;
  ReconstructionOptions options_;
};

/// One-shot reconstruction of one frame: see Reconstructor::reconstruct().
ReconstructionResult reconstruct_mesh(const MeshTopology& topology, const Eigen::Ref<const Eigen::VectorXd>& features,
                                      const Eigen::Ref<const Points>& reference, const ReconstructionOptions& options = {});

/// Positions and reports of a reconstructed sequence.
struct SequenceResult {
  RowMatrix positions;                        ///< m x 3#V, each row a frame's #V x 3 flattened row-major
  std::vector<ReconstructionReport> reports;  ///< m, one per frame
};

/// Reconstructs a sequence on several threads, each warm-starting along its own contiguous run of
/// frames with a copy of `prototype` (its options, but one factorisation thread each where there are
/// several workers; its factorisations are shared).
/// @param features m x 2#E, one frame per row; @param references m x 3#V, each row the #V x 3
/// reference of a frame flattened row-major; @param threads 0 for all hardware threads;
/// @param cancellation checked before each frame and each of accurate mode's iterations (null: none).
/// @throws std::invalid_argument on mismatched sizes or non-finite input; Cancelled once cancellation
///         is requested (every worker stops within a step).
SequenceResult reconstruct_sequence(const Reconstructor& prototype, const Eigen::Ref<const RowMatrix>& features,
                                    const Eigen::Ref<const RowMatrix>& references, int threads = 0,
                                    const Cancellation* cancellation = nullptr);

}  // namespace shape_manifold
