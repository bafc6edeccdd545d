#pragma once
// Small pieces that ride on a larger one (eyelash and eyebrow cards on a face, eyes in their sockets),
// carried along by the larger piece's surface next to them. Internal to the manifold.
//
// Each piece is placed on the keyframes on its own, which puts it where the vertex-space blend puts it;
// the larger piece next to it is rebuilt from blended lengths and angles, which puts its surface a little
// away from the vertex blend between keys, so that a card would sink into or float off the skin it sits
// on. carry() moves each such piece by the rigid motion that takes its anchors (the nearest vertices of
// larger pieces) from the vertex blend to where the frame has them. At a keyframe, where the two agree,
// nothing moves.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace shape_manifold::detail {

class PieceAnchors {
 public:
  // keyframes: n x 3#V. A piece is anchored to the kAnchors vertices of pieces at least kLargerBy times
  // larger (in vertices) nearest its centroid in keyframe 0, among those within twice its radius plus the
  // mesh's mean edge length; a piece with none there, and the largest pieces, are not anchored.
  PieceAnchors(const MeshTopology& topology, const RowMatrix& keyframes);

  // Most anchors a piece gets.
  static constexpr int kAnchors = 8;
  // How many times a piece's vertices the pieces it rides on have at least. A piece as large as the one
  // next to it (the halves of a mesh split along a seam, a garment over a body) is no card on a surface:
  // a few anchors close together would swing it by their fit's turn over its whole size.
  static constexpr std::size_t kLargerBy = 4;

  // Number of anchored pieces (none: carry() changes nothing).
  int anchored_count() const { return static_cast<int>(pieces_.size()); }

  // Moves each anchored piece of positions (#V x 3, a placed frame) by the weighted rigid fit of its
  // anchors from vertex_blend (the same frame's sum_j c_j X_j / sum_j c_j) onto positions (by their
  // mean shift alone where they lie on a line, about which a fit's turn is arbitrary), larger pieces
  // first, so that a piece anchored to one that is itself anchored follows its final place. A piece
  // whose every vertex is `held` (#V flags, StillRegions::held(), or empty for none) is one the keys
  // leave where it is: it follows only its anchors that are `still` too (#V flags, StillRegions::still())
  // and stays where it is if none is (an eye while the lids blink), rather than ride on a surface that
  // the keys move and it does not follow.
  void carry(Eigen::Ref<Points> positions, const Eigen::Ref<const Points>& vertex_blend,
             const Eigen::Ref<const Eigen::VectorXd>& held, const Eigen::Ref<const Eigen::VectorXd>& still) const;

 private:
  struct Anchored {
    std::vector<int> rows;     // the piece's vertices
    std::vector<int> anchors;  // its anchors' vertices
    Eigen::VectorXd weights;   // one per anchor: 1 / (distance^2 + mean edge length^2)
  };
  std::vector<Anchored> pieces_;  // larger pieces first
};

}  // namespace shape_manifold::detail
