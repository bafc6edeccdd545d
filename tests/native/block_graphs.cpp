#include "block_graphs.h"

#include <Eigen/Dense>

namespace shape_manifold::test {
namespace {

void join(Graph& graph, int a, int b) {
  graph[a].push_back(b);
  graph[b].push_back(a);
}

Graph path(int n) {
  Graph graph(n);
  for (int i = 0; i + 1 < n; ++i) join(graph, i, i + 1);
  return graph;
}

Graph grid(int width, int height) {
  Graph graph(width * height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (x + 1 < width) join(graph, y * width + x, y * width + x + 1);
      if (y + 1 < height) join(graph, y * width + x, (y + 1) * width + x);
    }
  }
  return graph;
}

Graph complete(int n) {
  Graph graph(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j) join(graph, i, j);
  }
  return graph;
}

Graph random_graph(int n, double p, unsigned seed) {
  std::mt19937 random(seed);
  std::bernoulli_distribution edge(p);
  Graph graph(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j) {
      if (edge(random)) join(graph, i, j);
    }
  }
  return graph;
}

// Two chains, a clique and isolated blocks, interleaved; with a repeated edge and a self-loop, which
// the analysis must ignore.
Graph disconnected() {
  Graph graph(30);
  for (int i = 0; i + 3 < 18; i += 3) join(graph, i, i + 3);
  for (int i = 1; i + 3 < 18; i += 3) join(graph, i, i + 3);
  for (int i = 18; i < 26; ++i) {
    for (int j = 18; j < i; ++j) join(graph, i, j);
  }
  join(graph, 0, 3);
  graph[7].push_back(7);
  return graph;
}

}  // namespace

Graph triangle_dual(int width, int height) {
  Graph graph(2 * width * height);
  auto lower = [&](int x, int y) { return 2 * (y * width + x); };
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      join(graph, lower(x, y), lower(x, y) + 1);                          // the diagonal of the square
      if (x + 1 < width) join(graph, lower(x, y) + 1, lower(x + 1, y));   // vertical edge
      if (y + 1 < height) join(graph, lower(x, y) + 1, lower(x, y + 1));  // horizontal edge
    }
  }
  return graph;
}

std::vector<NamedGraph> block_graph_families() {
  return {{"single", Graph(1)},
          {"pair", path(2)},
          {"path", path(40)},
          {"grid", grid(9, 7)},
          {"triangle_dual", triangle_dual(7, 6)},
          {"complete", complete(14)},
          {"random_sparse", random_graph(70, 0.05, 3)},
          {"random_dense", random_graph(40, 0.4, 5)},
          {"disconnected", disconnected()}};
}

Eigen::MatrixXd random_spd_blocks(const Graph& graph, std::mt19937& random) {
  const int n = static_cast<int>(graph.size());
  std::uniform_real_distribution<double> entry(-1.0, 1.0);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (int i = 0; i < n; ++i) {
    for (int j : graph[i]) {
      if (j >= i) continue;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) a(3 * i + r, 3 * j + c) = entry(random);
      }
      a.block<3, 3>(3 * j, 3 * i) = a.block<3, 3>(3 * i, 3 * j).transpose();
    }
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < r; ++c) a(3 * i + c, 3 * i + r) = a(3 * i + r, 3 * i + c) = entry(random);
    }
  }
  for (int r = 0; r < 3 * n; ++r) a(r, r) = a.row(r).cwiseAbs().sum() + 0.5 + 0.5 * std::abs(entry(random));
  return a;
}

}  // namespace shape_manifold::test
