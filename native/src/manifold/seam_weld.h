#pragma once
// Seams of a mesh cut into pieces along its UV seams or hard edges, as glTF imports and game exports store
// a mesh (one vertex per UV and normal): the copies of a vertex there coincide in every keyframe and
// move as one in Blender's blend. Rebuilt from lengths and angles on their own, the pieces would part
// along the cut between keys, and a piece would lose the bending across it. Internal to the manifold.
//
// SeamWeld joins such copies into one vertex, so that the manifold works on the mesh as it was before the
// cut, and gives every copy its vertex's position in each frame.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace shape_manifold::detail {

class SeamWeld {
 public:
  // The seams of `topology` in keyframes (n x 3#V), or null where there are none. Vertices are joined
  // where they lie on boundary edges and within kCoincident of their mean edge length of each other in
  // every keyframe, and only where they close a seam: each joined vertex is the end of a joined edge,
  // two boundary edges that become one edge of two triangles that do not lie back to back (the rims of a
  // double-sided card, whose triangles' third corners coincide too, stay apart). Copies that share a
  // triangle stay apart too.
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
