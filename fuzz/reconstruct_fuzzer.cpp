// Fuzz target of reconstruction: a small mesh of triangles and quads (duplicate, doubled, zero-area,
// non-manifold ones included: coordinates lie on a coarse grid, so coincident and collinear vertices
// are common), two poses of it and blends of their features, inside and outside [0, 1]. Every mesh the
// topology accepts must reconstruct in fast and accurate mode, finite, without any exception but the
// documented refusal of a blend with a negative target length.

#include "fuzz_input.h"
#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_reconstruction.h"
#include "shape_manifold/mesh_topology.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <vector>

namespace {

using shape_manifold::fuzz::FuzzInput;

std::optional<shape_manifold::MeshTopology> small_mesh(FuzzInput& input) {
  const int vertex_count = input.integer(3, 12);
  const int polygon_count = input.integer(1, 16);
  std::vector<int> corners, sizes;
  for (int p = 0; p < polygon_count; ++p) {
    sizes.push_back(input.integer(3, 4));
    for (int c = 0; c < sizes.back(); ++c) corners.push_back(input.integer(0, vertex_count - 1));
  }
  try {
    return shape_manifold::MeshTopology::from_polygons(vertex_count, corners, sizes);
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // a polygon repeating a vertex: refused, as documented
  }
}

shape_manifold::RowMatrix two_poses(FuzzInput& input, int vertex_count) {
  shape_manifold::RowMatrix poses(2, 3 * vertex_count);
  for (Eigen::Index i = 0; i < poses.size(); ++i) poses.data()[i] = input.integer(-4, 4) / 4.0;
  return poses;
}

void require(bool condition) {
  if (!condition) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput input(data, size);
  const std::optional<shape_manifold::MeshTopology> topology = small_mesh(input);
  if (!topology) return 0;
  const int V = topology->vertex_count();
  const shape_manifold::RowMatrix poses = two_poses(input, V);
  const shape_manifold::RowMatrix features = shape_manifold::pose_features(*topology, poses);
  for (const auto mode : {shape_manifold::ReconstructionMode::Fast, shape_manifold::ReconstructionMode::Accurate}) {
    shape_manifold::ReconstructionOptions options;
    options.mode = mode;
    options.max_shell_iterations = 20;
    shape_manifold::Reconstructor reconstructor(*topology, options);
    for (int frame = 0; frame < 2; ++frame) {  // the second frame may warm-start from the first
      const double t = input.real(-1.0, 2.0);
      const Eigen::VectorXd blend = ((1.0 - t) * features.row(0) + t * features.row(1)).transpose();
      const Eigen::RowVectorXd reference = (1.0 - t) * poses.row(0) + t * poses.row(1);
      const bool negative_length = (blend.tail(topology->edge_count()).array() < 0.0).any();
      try {
        const shape_manifold::ReconstructionResult result =
            reconstructor.reconstruct(blend, Eigen::Map<const shape_manifold::Points>(reference.data(), V, 3));
        require(result.positions.allFinite() && std::isfinite(result.report.energy));
      } catch (const std::invalid_argument&) {
        require(negative_length);
      }
    }
  }
  return 0;
}
