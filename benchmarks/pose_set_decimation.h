#pragma once
// Coarser versions of a pose set, for low-poly benchmarks: edge collapse on the first pose (CGAL's
// Surface_mesh_simplification, shortest edge first), keeping a subset of the vertices, each surviving
// vertex at its own position in every pose, so that the coarse poses are the same real motion.

#include "benchmark_meshes.h"

namespace shape_manifold::benchmarks {

// The set with its first pose's mesh collapsed to about `vertices` vertices (>= 4). Requires a
// manifold triangle mesh (throws std::invalid_argument otherwise, or when there are fewer vertices).
PoseSet decimate_pose_set(const PoseSet& set, int vertices);

}  // namespace shape_manifold::benchmarks
