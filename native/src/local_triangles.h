#pragma once
// Planar shapes of the triangles from their side lengths (law of cosines), the building blocks that the
// frame and position solves of the reconstruction place in space. Internal to the core.

#include "shape_manifold/mesh_topology.h"

#include <Eigen/Core>

namespace shape_manifold::detail {

// corners(t, 2k), corners(t, 2k + 1): corner k of triangle t in its own plane, counter-clockwise, the
// longest side on the x axis. Triangles whose lengths break a triangle inequality (or give a height
// below min_relative_height times the longest side) are repaired to that height: counted, not spread.
struct LocalTriangles {
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> corners;
  Eigen::VectorXd areas;  // #T, after repair
  int repaired_count = 0;
};

// Throws std::invalid_argument unless `features` is a target feature vector of the mesh: 2 x edge_count
// finite entries (angles, then lengths) with no negative length (the message names the edge).
void check_target_features(const Eigen::Ref<const Eigen::VectorXd>& features, int edge_count);

// lengths: #E target lengths, any sign; values below a small floor are raised to it.
LocalTriangles build_local_triangles(const MeshTopology& topology, const Eigen::Ref<const Eigen::VectorXd>& lengths,
                                     double min_relative_height);

// Lengths raised to a floor of 1e-6 times their mean magnitude, so that no side is zero or negative.
Eigen::VectorXd floored_lengths(const Eigen::Ref<const Eigen::VectorXd>& lengths);

}  // namespace shape_manifold::detail
