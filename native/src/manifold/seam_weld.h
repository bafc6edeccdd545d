#pragma once
// Vertices that coincide in every keyframe and move as one in Blender's blend: the copies of a mesh cut
// into pieces along its UV seams and hard edges, as glTF imports and game exports store a mesh (one vertex
// per UV and normal), and the doubled vertices an extrusion that was cancelled leaves, joined to their
// originals by edges of no length. Rebuilt from lengths and angles on their own, the pieces would part
// along the cut between keys and lose the bending across it, and an edge of no length has no direction
// to rebuild. Internal to the manifold.
//
// SeamWeld joins such vertices into one, so that the manifold works on the mesh as it was before the cut
// or without the doubles (the triangles round an edge of no length, which have no area, drop out), and
// gives every copy its vertex's position in each frame.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace shape_manifold::detail {

class SeamWeld {
 public:
  // What of `topology` to join in keyframes (n x 3#V), or null where nothing is. Vertices on boundary
  // edges or on edges of no length are joined where they lie within kCoincident of their mean edge length
  // of each other in every keyframe, and only where that closes a seam or collapses an edge of no length:
  // each joined vertex ends an edge that two triangles from different edges come to share, not lying back
  // to back (the rims of a double-sided card, whose triangles' third corners coincide too, stay apart), or
  // ends an edge of no length; and no edge gets more than two triangles, or two of one piece that run it
  // the same way.
  static std::unique_ptr<const SeamWeld> find(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes);

  // Share of the mean edge length within which copies coincide in every keyframe.
  static constexpr double kCoincident = 1e-5;

  // The connectivity with the seams closed: #W vertices, the joined copies of a vertex numbered as the
  // first of them (so a mesh cut open is numbered as before the cut).
  const MeshTopology& topology() const { return welded_; }
  // The connectivity and keyframes as given (#V vertices).
  const MeshTopology& input_topology() const { return input_; }
  const RowMatrix& input_keyframes() const { return input_keyframes_; }
  // The keyframes (n x 3#W) with each joined vertex at the mean of its copies.
  const RowMatrix& keyframes() const { return keyframes_; }
  // Number of vertices joined to another (#V - #W).
  int joined_count() const { return input_.vertex_count() - welded_.vertex_count(); }

  // m x 3#W frames (rows) -> m x 3#V: each copy at its vertex's position.
  RowMatrix expand_rows(const RowMatrix& frames) const;
  // #W x 3 -> #V x 3.
  Points expand(const Eigen::Ref<const Points>& positions) const;

 private:
  SeamWeld(const MeshTopology& input, const Eigen::Ref<const RowMatrix>& keyframes, std::vector<int> welded_of, int welded_count);

  MeshTopology input_;
  RowMatrix input_keyframes_;
  std::vector<int> welded_of_;  // #V: the welded vertex of each vertex
  MeshTopology welded_;
  RowMatrix keyframes_;
};

}  // namespace shape_manifold::detail
