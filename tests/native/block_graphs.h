#pragma once
// Sparsity families for the tests of the sparse block Cholesky and its analysis: graphs whose
// elimination behaves differently (chains, grids, dense cliques, random and disconnected graphs),
// and random symmetric positive definite 3 x 3-block matrices on them.

#include <Eigen/Core>

#include <random>
#include <string>
#include <vector>

namespace shape_manifold::test {

using Graph = std::vector<std::vector<int>>;

struct NamedGraph {
  std::string name;
  Graph graph;
};

// Triangles of a width x height grid of squares cut in two, joined across shared edges: the dual
// graphs of the frame solve, at any size.
Graph triangle_dual(int width, int height);

// Every family, each small enough for a dense reference solve.
std::vector<NamedGraph> block_graph_families();

// A dense symmetric matrix with random 3 x 3 blocks where the graph has edges, made strictly
// diagonally dominant (so positive definite).
Eigen::MatrixXd random_spd_blocks(const Graph& graph, std::mt19937& random);

}  // namespace shape_manifold::test
