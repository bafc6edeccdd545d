#pragma once
/// @file shell_energy.h
/// Discrete-shell energy of a mesh against target features (Froehlich and Botsch 2011): the measure
/// of how well positions realise a (possibly blended, not exactly realisable) feature vector, and the
/// objective of the accurate reconstruction mode (paper section 4.3.2).
///
///   E(x) = sum_e a_e (l_e(x) - L_e)^2 + mu sum_{interior e} b_e (theta_e(x) - Theta_e)^2
///          + kappa sum_t ((|T_t(x)| - |T_t|) / |T_t|)^2,
///   a_e = 1 / L_e^2,  b_e = L_e^2 / A_e,  A_e = (|T1| + |T2|) / 3 of the target triangles,
/// with the angle difference wrapped into (-pi, pi] and |T_t| the area of target triangle t (from the
/// target lengths, repaired as the reconstruction repairs them). Every term is scale-free. The area
/// term is the one of Grinspun et al. 2003 (Discrete Shells): lengths alone hardly resist pressing a
/// thin triangle flat (its lengths change by the square of its height), and a flat triangle's normal
/// is free, so without it a blend's bending residuals are lowered by flattening triangles.

#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace shape_manifold {

/// One residual of the energy and its gradient with respect to the (2 or 4) vertices it involves.
struct ResidualGradient {
  std::array<int, 4> vertices{};                 ///< vertex indices; the first `count` are used
  std::array<Eigen::Vector3d, 4> gradient{};     ///< d residual / d position of each vertex
  int count = 0;                                 ///< 2 for a length residual, 4 for a bending one, 3 for an area one
};

/// The energy for one target feature vector, with its weights precomputed.
class ShellEnergy {
 public:
  /// @param features 2#E target feature vector (angles, then lengths; see mesh_features()).
  /// @param bending_weight mu >= 0.
  /// @param area_weight kappa >= 0.
  /// @param min_relative_height triangle repair threshold used for the target areas.
  /// @throws std::invalid_argument on a feature vector of the wrong size, a NaN or infinite entry or a
  ///         negative length (the message names the edge), or a bending or area weight that is negative
  ///         or not finite.
  ShellEnergy(const MeshTopology& topology, const Eigen::Ref<const Eigen::VectorXd>& features,
              double bending_weight = kDefaultBendingWeight, double area_weight = kDefaultAreaWeight,
              double min_relative_height = 1e-4);

  /// mu of a ShellEnergy unless told otherwise: bending a hundred times softer than stretching, as in
  /// a thin shell, so that a blend no mesh realises keeps its edge lengths and gives up on its angles
  /// (bending as stiff as stretching, mu = 1, lets the contradicting angles of a blended face stretch
  /// edges to several times their length).
  static constexpr double kDefaultBendingWeight = 0.01;
  /// kappa of a ShellEnergy unless told otherwise.
  static constexpr double kDefaultAreaWeight = 30.0;

  /// Adds rho sum_v |x_v - a_v|^2 / h_v^2 to the energy, a pull towards `anchor` (#V x 3), h_v the
  /// mean target length of v's edges (vertices on no edge are not pulled): scale-free like the other
  /// terms. rho = 0 takes the pull out again.
  /// @throws std::invalid_argument if anchor has other than #V x 3 entries or a non-finite one, or rho
  ///         is negative or not finite.
  void anchor(const Eigen::Ref<const Points>& anchor, double rho);
  /// Number of residuals: #E length terms, one bending term per interior edge, one area term per
  /// triangle (zero when kappa is 0), then, once anchor() has been called, 3 per vertex.
  int residual_count() const { return static_cast<int>(weights_.size() + 3 * anchor_weights_.size()); }

  /// E(x) for #V x 3 positions.
  double value(const Eigen::Ref<const Points>& positions) const;

  /// Weighted residuals r (E = |r|^2) at #V x 3 positions and, when `gradients` is not null, each
  /// residual's gradient.
  void linearize(const Eigen::Ref<const Points>& positions, Eigen::VectorXd& residuals,
                 std::vector<ResidualGradient>* gradients) const;

  /// Largest |l_e(x) - L_e| / L_e over the edges, for #V x 3 positions.
  double max_relative_length_error(const Eigen::Ref<const Points>& positions) const;

  /// Mean |l_e(x) - L_e| / L_e over the edges, for #V x 3 positions.
  double mean_relative_length_error(const Eigen::Ref<const Points>& positions) const;

 private:
  const MeshTopology* topology_;
  Eigen::VectorXd target_angles_;   // #E
  Eigen::VectorXd target_lengths_;  // #E, floored positive
  Eigen::VectorXd target_areas_;    // #T, of the repaired target triangles
  Eigen::VectorXd weights_;         // sqrt of a_e, sqrt of mu b_e per interior edge, sqrt(kappa) / |T_t|
  Points anchor_;                   // #V x 3 once anchored, else empty
  Eigen::VectorXd anchor_weights_;  // sqrt(rho) / h_v per vertex once anchored, else empty
};

/// One-shot E(x): see ShellEnergy.
double shell_energy(const MeshTopology& topology, const Eigen::Ref<const Points>& positions,
                    const Eigen::Ref<const Eigen::VectorXd>& features,
                    double bending_weight = ShellEnergy::kDefaultBendingWeight,
                    double area_weight = ShellEnergy::kDefaultAreaWeight);

}  // namespace shape_manifold
