#pragma once
// Fill-reducing elimination orders of a sparse symmetric graph, for the block Cholesky analysis.
// Neither wins everywhere on the frame solve's dual graphs: approximate minimum degree needs about
// 15% fewer operations on meshes of 5k to 8k vertices, METIS nested dissection about 20% fewer at
// 135k vertices; BlockPattern takes the cheaper. (A level-set nested dissection of our own, tried
// before, needed five times the operations of minimum degree: its separators are long on these
// graphs.) METIS stays private to the source. Internal.

#include <vector>

namespace shape_manifold::detail {

// `neighbours`: for each vertex, the others it is joined to (symmetric lists; repeats and loops are
// ignored). Both return the vertices in elimination order.
std::vector<int> minimum_degree_order(const std::vector<std::vector<int>>& neighbours);
std::vector<int> nested_dissection_order(const std::vector<std::vector<int>>& neighbours);

}  // namespace shape_manifold::detail
