#pragma once
// Fill-reducing elimination orders of a sparse symmetric graph, for the block Cholesky analysis.
// Neither wins everywhere on the frame solve's dual graphs (minimum degree on small meshes, METIS
// nested dissection on large ones), so BlockPattern counts the operations of both and takes the
// cheaper. METIS stays private to the source. Internal.

#include <vector>

namespace shape_manifold::detail {

// `neighbours`: for each vertex, the others it is joined to (symmetric lists; repeats and loops are
// ignored). Both return the vertices in elimination order.
std::vector<int> minimum_degree_order(const std::vector<std::vector<int>>& neighbours);
std::vector<int> nested_dissection_order(const std::vector<std::vector<int>>& neighbours);

}  // namespace shape_manifold::detail
