#pragma once
// The turn that a vertex's ring of triangles makes when it is rebuilt from lengths and dihedral angles
// alone. Internal to the core.
//
// Walking once round a vertex, triangle by triangle (a turn about the normal by the corner angle, then one
// about the next spoke by its dihedral angle), composes to the identity on every real pose. Lifted to unit
// quaternions, with each angle taken as the real number the features hold rather than modulo 2 pi, the walk
// ends at +1 or -1, and adding 2 pi to one spoke's angle flips that sign. So two poses whose signs differ at
// a vertex cannot be blended without the ring's walk passing a half turn somewhere between them (a path
// in the quaternions from +1 to -1 crosses w = 0): there the lengths and angles describe no ring at all,
// and the frame solve cannot close it.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

#include <vector>

namespace shape_manifold::detail {

// Every vertex whose triangles close up around it over interior edges, its ring as a cycle of spokes.
struct VertexRings {
  std::vector<int> vertex;   // the ring's vertex, one entry per ring
  std::vector<int> offsets;  // ring k's steps are [offsets[k], offsets[k + 1]); #rings + 1 entries
  // Step i of a ring goes through triangle (v, p_i, p_{i+1}): spoke[i] is edge (v, p_i), rim[i] edge
  // (p_i, p_{i+1}); the step's dihedral angle is that of spoke[i + 1] (cyclically).
  std::vector<int> spoke, rim;
  int count() const { return static_cast<int>(vertex.size()); }
};

// The closed rings of `topology`. Vertices on a boundary, seam or non-manifold edge have none, and so do
// vertices whose triangles form more than one fan (two pieces touching at a vertex).
VertexRings vertex_rings(const MeshTopology& topology);

// The w component of each ring's walk (see above) for one feature vector (2#E: angles, then lengths):
// +-1 on a real pose without degenerate triangles, in [-1, 1] for blends. A corner next to a side of length
// 0 counts as angle 0.
Eigen::VectorXd ring_walk_w(const VertexRings& rings, const Eigen::Ref<const Eigen::VectorXd>& features);

// A walk closer than this to +-1 counts as closed. A ring round the collapsed corner of a triangle squashed
// to a point or a segment ends far from +-1 and does not; rings next to it end near +-1.
inline constexpr double kClosedRingWalk = 0.9;

// Where an edge's angles pass +-pi in some poses (a fold through itself) and its principal values (in
// [-pi, pi], the arc that does not pass +-pi) would leave the rings at both its ends walked alike by every
// pose where some pose walked them the other way, takes the principal values. Only rings whose walk closes
// (kClosedRingWalk) in every pose count. One pass over the edges in index order: an edge taken leaves its
// rings agreeing, and no later edge can then mend its other end without breaking them, so a second pass
// would take nothing; where two edges could each mend one ring, the first in index order does. Returns the
// number of columns changed. @param features n x 2#E, angles then lengths.
int take_fold_free_arcs_where_rings_agree(const MeshTopology& topology, Eigen::Ref<RowMatrix> features);

}  // namespace shape_manifold::detail
