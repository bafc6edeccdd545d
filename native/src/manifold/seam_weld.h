#pragma once
// Vertices that coincide in every keyframe and move as one in Blender's blend: the copies of a mesh cut
// into pieces along its UV seams and hard edges, as glTF imports and game exports store a mesh (one vertex
// per UV and normal), the doubled vertices an extrusion that was cancelled leaves, joined to their
// originals by edges of no length, and vertices that merely lie on each other (the two sides of a
// double-sided card). Rebuilt from lengths and angles on their own, the pieces would part along the cut
// between keys and lose the bending across it, an edge of no length has no direction to rebuild, and
// vertices on each other drift apart. Internal to the manifold.
//
// SeamWeld joins the copies along seams and edges of no length into one vertex, so that the manifold
// works on the mesh as it was before the cut or without the doubles (the triangles round an edge of no
// length, which have no area, drop out); every other group of vertices at one place in every keyframe is
// tied: the frames put them at their mean. Each vertex then gets the blend of its own small offsets from
// there in the keyframes, so that every keyframe stays exactly as it was.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace shape_manifold::detail {

class SeamWeld {
 public:
  // What of `topology` to join and tie in keyframes (n x 3#V), or null where nothing is. Vertices are at
  // one place where they lie within kCoincident of the mean edge length of each other in every keyframe.
  // Two boundary edges whose ends are at the same places are joined where their triangles run them
  // opposite ways; where an edge could pair with several there (a double-sided card cut into quads, each
  // side's edges lying on the other's), it pairs with the one whose triangle faces its own way clearly
  // best, if that one chooses it too. The ends of an edge at one place are joined. Joins that would give
  // an edge more than two triangles, or two that run it the same way, are undone, and so are vertices
  // joined to nothing along an edge.
  static std::unique_ptr<const SeamWeld> find(const MeshTopology& topology, const Eigen::Ref<const RowMatrix>& keyframes);

  // Share of the mean edge length within which copies coincide in every keyframe.
  static constexpr double kCoincident = 1e-4;

  // The connectivity with the seams closed: #W vertices, the joined copies of a vertex numbered as the
  // first of them (so a mesh cut open is numbered as before the cut).
  const MeshTopology& topology() const { return welded_; }
  // The connectivity and keyframes as given (#V vertices).
  const MeshTopology& input_topology() const { return input_; }
  const RowMatrix& input_keyframes() const { return input_keyframes_; }
  // The keyframes (n x 3#W) with each welded vertex at the mean of its copies.
  const RowMatrix& keyframes() const { return keyframes_; }
  // Number of vertices that lie on another in every keyframe and move as one with it: #V less the places
  // they take.
  int joined_count() const;

  // A frame of the welded vertices (#W x 3) of these weights over the keyframes (n) -> #V x 3: each vertex
  // at its welded vertex's position, or at the mean of the welded vertices at its place, plus the blend by
  // the weights of its offsets from there in the keyframes (so that each keyframe is its own, exactly).
  Points expand(const Eigen::Ref<const Points>& positions, const Eigen::Ref<const Eigen::VectorXd>& weights) const;
  // m x 3#W frames (rows) with m x n weights -> m x 3#V, each row as expand() does it.
  RowMatrix expand_rows(const RowMatrix& frames, const RowMatrix& weights) const;

 private:
  SeamWeld(const MeshTopology& input, const Eigen::Ref<const RowMatrix>& keyframes, std::vector<int> welded_of,
           int welded_count, std::vector<std::vector<int>> ties);

  // #W x 3 -> #V x 3: each vertex at its welded vertex's position, or at the mean of those at its place.
  Points placed(const Eigen::Ref<const Points>& positions) const;

  MeshTopology input_;
  RowMatrix input_keyframes_;
  std::vector<int> welded_of_;           // #V: the welded vertex of each vertex
  std::vector<std::vector<int>> ties_;   // vertices at one place in every keyframe that stay apart
  std::vector<int> moved_;               // the vertices joined or tied to another
  RowMatrix offsets_;                    // n x 3 * moved_.size(): their offsets in the keyframes
  MeshTopology welded_;
  RowMatrix keyframes_;
};

}  // namespace shape_manifold::detail
