#include "block_pattern.h"

#include "fill_reducing_order.h"

#include <algorithm>
#include <future>

namespace shape_manifold::detail {
namespace {

using Graph = std::vector<std::vector<int>>;

std::vector<int> positions_of(const std::vector<int>& order) {
  std::vector<int> position(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) position[order[k]] = static_cast<int>(k);
  return position;
}

// Elimination tree of the graph eliminated in `order` (Liu's algorithm, with path compression):
// parent[k] is the first row below the diagonal in column k of L, -1 at roots.
std::vector<int> elimination_tree(const Graph& graph, const std::vector<int>& order) {
  const std::vector<int> position = positions_of(order);
  const int n = static_cast<int>(order.size());
  std::vector<int> parent(n, -1), ancestor(n, -1);
  for (int k = 0; k < n; ++k) {
    for (int j : graph[order[k]]) {
      for (int r = position[j]; r >= 0 && r < k;) {
        const int next = ancestor[r];
        ancestor[r] = k;
        if (next < 0) parent[r] = k;
        r = next;
      }
    }
  }
  return parent;
}

// Depth-first postorder of a forest. Same fill, and each subtree becomes a run of consecutive
// columns, which is what lets supernodes be contiguous panels.
std::vector<int> postorder(const std::vector<int>& parent) {
  const int n = static_cast<int>(parent.size());
  std::vector<int> first_child(n, -1), next_sibling(n, -1);
  for (int k = n - 1; k >= 0; --k) {
    if (parent[k] >= 0) {
      next_sibling[k] = first_child[parent[k]];
      first_child[parent[k]] = k;
    }
  }
  std::vector<int> post, stack;
  post.reserve(n);
  for (int root = 0; root < n; ++root) {
    if (parent[root] >= 0) continue;
    stack.push_back(root);
    while (!stack.empty()) {
      const int k = stack.back();
      if (first_child[k] >= 0) {  // descend; the child is unlinked so that k is finished next time
        const int child = first_child[k];
        first_child[k] = next_sibling[child];
        stack.push_back(child);
      } else {
        post.push_back(k);
        stack.pop_back();
      }
    }
  }
  return post;
}

// Structure of L by columns, diagonal first: column k holds the rows of A's column k and of its
// children's columns in the elimination tree, below k.
struct Columns {
  std::vector<int> offsets, rows;
  int count(int k) const { return offsets[k + 1] - offsets[k]; }
  int parent(int k) const { return count(k) > 1 ? rows[offsets[k] + 1] : -1; }
};

Columns column_structure(const std::vector<int>& a_offsets, const std::vector<int>& a_rows) {
  const int n = static_cast<int>(a_offsets.size()) - 1;
  Columns l;
  std::vector<std::vector<int>> children(n);
  std::vector<int> mark(n, -1), column;
  l.offsets.assign(1, 0);
  for (int k = 0; k < n; ++k) {
    column.assign(1, k);
    mark[k] = k;
    auto take = [&](int r) {
      if (r > k && mark[r] != k) {
        mark[r] = k;
        column.push_back(r);
      }
    };
    for (int p = a_offsets[k] + 1; p < a_offsets[k + 1]; ++p) take(a_rows[p]);
    for (int c : children[k]) {
      for (int p = l.offsets[c] + 1; p < l.offsets[c + 1]; ++p) take(l.rows[p]);
    }
    std::sort(column.begin() + 1, column.end());
    if (column.size() > 1) children[column[1]].push_back(k);
    l.rows.insert(l.rows.end(), column.begin(), column.end());
    l.offsets.push_back(static_cast<int>(l.rows.size()));
    std::vector<int>().swap(children[k]);
  }
  return l;
}

// Fundamental supernodes: column k + 1 joins column k when it is k's parent and has k's structure
// without k. Returns the first column of each, and n at the end. (No relaxed amalgamation: merging
// supernodes at the price of explicit zeros costs memory and does not speed up the strip kernel.)
std::vector<int> fundamental_supernodes(const Columns& l) {
  const int n = static_cast<int>(l.offsets.size()) - 1;
  std::vector<int> starts;
  for (int k = 0; k < n; ++k) {
    if (k == 0 || l.parent(k - 1) != k || l.count(k - 1) != l.count(k) + 1) starts.push_back(k);
  }
  starts.push_back(n);
  return starts;
}

// One candidate order, postordered, with the lower triangle of the permuted A by columns (the
// diagonal block first in each) and the structure of L.
struct Analysis {
  std::vector<int> position, a_offsets, a_rows;
  Columns l;
  double operations() const {  // of the factorisation, up to a constant: sum of squared column counts
    double sum = 0.0;
    for (std::size_t k = 0; k + 1 < l.offsets.size(); ++k) sum += static_cast<double>(l.count(static_cast<int>(k))) * l.count(static_cast<int>(k));
    return sum;
  }
};

Analysis analyse(const Graph& graph, const std::vector<int>& fill_order) {
  const int n = static_cast<int>(graph.size());
  const std::vector<int> post = postorder(elimination_tree(graph, fill_order));
  std::vector<int> order(n);
  for (int k = 0; k < n; ++k) order[k] = fill_order[post[k]];
  Analysis a;
  a.position = positions_of(order);
  std::vector<std::vector<int>> lower(n);
  for (int i = 0; i < n; ++i) {
    for (int j : graph[i]) {
      const int r = a.position[i], c = a.position[j];
      if (r > c) lower[c].push_back(r);
    }
  }
  a.a_offsets.assign(1, 0);
  for (int k = 0; k < n; ++k) {
    std::sort(lower[k].begin(), lower[k].end());
    lower[k].erase(std::unique(lower[k].begin(), lower[k].end()), lower[k].end());
    a.a_rows.push_back(k);
    a.a_rows.insert(a.a_rows.end(), lower[k].begin(), lower[k].end());
    a.a_offsets.push_back(static_cast<int>(a.a_rows.size()));
  }
  a.l = column_structure(a.a_offsets, a.a_rows);
  return a;
}

// The panels: supernode [starts[s], starts[s + 1]) has its columns and then the rows of its last
// column below them.
void build_panels(const Columns& l, const std::vector<int>& starts, BlockPattern& p) {
  const int count = static_cast<int>(starts.size()) - 1;
  std::size_t values = 0;
  for (int s = 0; s < count; ++s) {
    BlockPattern::Supernode node{starts[s], starts[s + 1], static_cast<int>(p.rows.size()), 0, values, 0, 0};
    for (int k = node.first_column; k < node.end_column; ++k) p.rows.push_back(k);
    const int last = node.end_column - 1;
    p.rows.insert(p.rows.end(), l.rows.begin() + l.offsets[last] + 1, l.rows.begin() + l.offsets[last + 1]);
    node.rows_end = static_cast<int>(p.rows.size());
    const std::size_t r = node.row_count(), c = node.column_count();
    values += 9 * (c * r - c * (c - 1) / 2);  // the lower trapezoid of blocks
    p.supernodes.push_back(node);
  }
  p.factor_size = values;
}

// Which supernodes update which: the rows of a supernode below its columns, in runs that fall in
// the columns of one later supernode, its ancestors in the supernodal tree.
void collect_updates(BlockPattern& p) {
  const int count = static_cast<int>(p.supernodes.size());
  std::vector<int> of_column(p.size());
  for (int s = 0; s < count; ++s) {
    std::fill(of_column.begin() + p.supernodes[s].first_column, of_column.begin() + p.supernodes[s].end_column, s);
  }
  std::vector<std::vector<BlockPattern::Update>> received(count);
  for (int s = 0; s < count; ++s) {
    const BlockPattern::Supernode& node = p.supernodes[s];
    for (int q = node.rows_begin + node.column_count(); q < node.rows_end;) {
      const int target = of_column[p.rows[q]];
      int end = q;
      while (end < node.rows_end && of_column[p.rows[end]] == target) ++end;
      received[target].push_back({s, q, end});
      q = end;
    }
  }
  for (int s = 0; s < count; ++s) {
    p.supernodes[s].updates_begin = static_cast<int>(p.updates.size());
    p.updates.insert(p.updates.end(), received[s].begin(), received[s].end());
    p.supernodes[s].updates_end = static_cast<int>(p.updates.size());
  }
}

// Multiply-adds of each supernode's own factorisation and of the updates it receives, and its parent
// (the first supernode it updates).
void supernode_work(const BlockPattern& p, std::vector<double>& work, std::vector<int>& parent) {
  const int count = static_cast<int>(p.supernodes.size());
  work.assign(count, 0.0);
  parent.assign(count, -1);
  for (int s = 0; s < count; ++s) {
    const BlockPattern::Supernode& node = p.supernodes[s];
    const double columns = 3.0 * node.column_count(), rows = 3.0 * node.row_count();
    work[s] += columns * (rows * rows - rows * columns + columns * columns / 3.0);
    for (int u = node.updates_begin; u < node.updates_end; ++u) {
      const BlockPattern::Update& update = p.updates[u];
      const BlockPattern::Supernode& source = p.supernodes[update.source];
      work[s] += 27.0 * (source.rows_end - update.rows_begin) * (update.rows_end - update.rows_begin) * source.column_count();
      if (parent[update.source] < 0) parent[update.source] = s;
    }
  }
}

// Proportional mapping onto two threads: starting from the roots, the heaviest subtree is replaced by
// its children (its root joining the ancestors) while that shortens the estimated time, the larger
// of the two greedily filled bins plus the ancestors; at most 64 steps (the separators near the top
// are few and heavy: on the 135k-vertex horse the best split leaves about a tenth of the work serial).
void split_tree(BlockPattern& p) {
  const int count = static_cast<int>(p.supernodes.size());
  std::vector<double> work, subtree;
  std::vector<int> parent;
  supernode_work(p, work, parent);
  subtree = work;
  std::vector<int> first(count);
  std::vector<std::vector<int>> children(count);
  std::vector<int> front;
  for (int s = 0; s < count; ++s) first[s] = s;
  for (int s = 0; s < count; ++s) {  // children come before their parents in postorder
    if (parent[s] < 0) {
      front.push_back(s);
      continue;
    }
    subtree[parent[s]] += subtree[s];
    first[parent[s]] = std::min(first[parent[s]], first[s]);
    children[parent[s]].push_back(s);
  }
  auto by_work = [&](int a, int b) { return subtree[a] > subtree[b] || (subtree[a] == subtree[b] && a < b); };
  std::vector<int> top, best_front = front, best_top;
  double serial = 0.0, best = -1.0;
  for (int step = 0; step < 64 && !front.empty(); ++step) {
    std::sort(front.begin(), front.end(), by_work);
    std::array<double, 2> bins{0.0, 0.0};
    for (int s : front) bins[bins[0] <= bins[1] ? 0 : 1] += subtree[s];
    const double estimate = serial + std::max(bins[0], bins[1]);
    if (best < 0.0 || estimate < best) {
      best = estimate;
      best_front = front;
      best_top = top;
    }
    const int heaviest = front.front();
    front.erase(front.begin());
    top.push_back(heaviest);
    serial += work[heaviest];
    front.insert(front.end(), children[heaviest].begin(), children[heaviest].end());
  }
  std::sort(best_front.begin(), best_front.end(), by_work);
  std::array<double, 2> bins{0.0, 0.0};
  for (int s : best_front) {
    const int bin = bins[0] <= bins[1] ? 0 : 1;
    bins[bin] += subtree[s];
    p.subtrees[bin].emplace_back(first[s], s + 1);
  }
  for (auto& runs : p.subtrees) std::sort(runs.begin(), runs.end());
  std::sort(best_top.begin(), best_top.end());
  p.ancestors = std::move(best_top);
}

}  // namespace

BlockPattern::BlockPattern(const Graph& neighbours) {
  // Both orders are analysed and the cheaper kept (see fill_reducing_order.h), side by side: setup
  // happens once per topology, but the user waits for it.
  std::future<Analysis> minimum_degree =
      std::async(std::launch::async, [&neighbours] { return analyse(neighbours, minimum_degree_order(neighbours)); });
  Analysis best = analyse(neighbours, nested_dissection_order(neighbours));
  Analysis other = minimum_degree.get();
  if (other.operations() < best.operations()) best = std::move(other);
  position = std::move(best.position);
  a_offsets = std::move(best.a_offsets);
  a_rows = std::move(best.a_rows);
  diagonal_slot.assign(position.size(), 0);
  for (std::size_t i = 0; i < position.size(); ++i) diagonal_slot[i] = a_offsets[position[i]];
  build_panels(best.l, fundamental_supernodes(best.l), *this);
  collect_updates(*this);
  split_tree(*this);
}

std::pair<int, bool> BlockPattern::off_diagonal_slot(int i, int j) const {
  int r = position[i], c = position[j];
  const bool transposed = r < c;
  if (transposed) std::swap(r, c);
  const auto begin = a_rows.begin() + a_offsets[c] + 1, end = a_rows.begin() + a_offsets[c + 1];
  return {static_cast<int>(std::lower_bound(begin, end, r) - a_rows.begin()), transposed};
}

}  // namespace shape_manifold::detail
