#pragma once
// What the reference (the shape the caller places a frame on, normally the vertex blend) says about
// the triangles' frames: for each triangle the linear map that carries its local shape onto the
// reference's triangle, scaled to a rotation's size, and how far the frame solve may lean on it.
// Where the blended features contradict themselves (angles blended through a fold, parts held only
// by such edges), the frame solve takes the frames from these maps instead. Internal to the core.

#include "core/local_triangles.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <vector>

namespace shape_manifold::detail {

struct ReferenceFrames {
  // #T maps, local coordinates (x, y, 0) -> space: the least-squares map of the local corners onto the
  // reference corners in the plane's two columns, their normalised cross product in the third, all
  // divided by the in-plane columns' RMS norm. A rotation when the reference triangle is the local one
  // turned; it collapses continuously (no flip) as the reference triangle degenerates.
  std::vector<Eigen::Matrix3d> maps;
  // #T weights in [0, 1]: the smallest placement weight of the triangle's corners (over the largest),
  // times min(1, the map's squared RMS column norm) (0 for a reference triangle collapsed to a point),
  // times the reference's fitness for the whole frame: 1 / (1 + (d / kFitLength)^8), d the mean over
  // edges of |reference length - target length| / target length. A vertex blend of a near-isometric
  // motion (a face) keeps its lengths to about a percent and is leaned on; one of parts that turn far
  // (a limb swinging, whose vertex blend shrinks) is not.
  Eigen::VectorXd trust;
};

// Fitness scale of the reference: mean relative length error at which the trust halves.
inline constexpr double kFitLength = 0.015;

// @param lengths #E target lengths; @param placement_weights #V or empty (every vertex 1).
ReferenceFrames reference_frames(const MeshTopology& topology, const LocalTriangles& local,
                                 const Eigen::Ref<const Points>& reference, const Eigen::Ref<const Eigen::VectorXd>& lengths,
                                 const Eigen::VectorXd& placement_weights);

}  // namespace shape_manifold::detail
