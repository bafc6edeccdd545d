#pragma once
// Vertices that no keyframe moves (the back of a head whose shape keys move only the face, a body whose
// keys move only an arm), held where the keyframes have them in every frame. Internal to the manifold.
//
// The vertex-space blend is exact on such vertices for any weights; the reconstruction from blended
// lengths and angles is not quite: its global solves spread what the moving parts' blends cannot
// realise over the whole piece, so the untouched part would sway a little between keys. hold() fits
// each piece rigidly onto the blend by its held vertices, then moves the held vertices onto the blend
// and spreads that last offset smoothly over the rest (a harmonic correction), so that no seam forms
// where held and moving vertices meet.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>
#include <Eigen/SparseCholesky>

#include <vector>

namespace shape_manifold::detail {

class StillRegions {
 public:
  // keyframes: n x 3#V (row j keyframe j's #V x 3 positions, row-major). A vertex is still when no
  // keyframe puts it further than kStill times its mean edge length from keyframe 0's position, and
  // held when it and all its neighbours are still.
  StillRegions(const MeshTopology& topology, const RowMatrix& keyframes);

  // Share of a vertex's mean edge length within which every keyframe must keep it to be held.
  static constexpr double kStill = 1e-3;

  // Number of held vertices (none: hold() changes nothing).
  int held_count() const { return held_count_; }
  // #V flags: 1 for held vertices.
  const Eigen::VectorXd& held() const { return held_; }
  // #V flags: 1 for still vertices, held or not.
  const Eigen::VectorXd& still() const { return still_; }

  // Moves positions (#V x 3, a placed frame) so that held vertices take their positions in
  // vertex_blend (the same frame's sum_j c_j X_j / sum_j c_j) and the rest follows smoothly; the rigid
  // fit weighs each vertex by placement_weights too (#V, or empty for all 1). At a keyframe, where
  // positions and vertex_blend agree, nothing moves.
  void hold(Eigen::Ref<Points> positions, const Eigen::Ref<const Points>& vertex_blend,
            const Eigen::Ref<const Eigen::VectorXd>& placement_weights) const;

 private:
  Eigen::VectorXd held_;
  Eigen::VectorXd still_;
  int held_count_ = 0;
  std::vector<std::vector<int>> held_pieces_;  // the vertices of each connected piece with a held vertex
  void factor_correction(const MeshTopology& topology);

  std::vector<int> free_;           // the vertices that are not held, in the order of the correction's unknowns
  std::vector<int> held_vertices_;  // the held vertices, in the order of the coupling's columns
  // The correction u is harmonic on the free vertices (graph Laplacian, unit edge weights) and equal to
  // the offset onto the blend on held ones: the free rows of the Laplacian, plus a faint pull towards 0
  // that keeps a piece without held vertices from floating; factored once.
  Eigen::SparseMatrix<double> coupling_;  // free x held block of the Laplacian
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> correction_;
};

}  // namespace shape_manifold::detail
