#include "block_cholesky.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>

#include <algorithm>

namespace shape_manifold::detail {
namespace {

using Graph = std::vector<std::vector<int>>;

std::vector<int> minimum_degree_order(const Graph& graph) {
  const int n = static_cast<int>(graph.size());
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i) {
    entries.emplace_back(i, i, 1.0);
    for (int j : graph[i]) entries.emplace_back(i, j, 1.0);
  }
  Eigen::SparseMatrix<double> pattern(n, n);
  pattern.setFromTriplets(entries.begin(), entries.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> permutation;
  Eigen::AMDOrdering<int>()(pattern, permutation);
  return std::vector<int>(permutation.indices().data(), permutation.indices().data() + n);
}

// Structure of L for an elimination order: column k holds the rows of A's column k and of its
// children's columns in the elimination tree, below k; its parent is its first row below the diagonal.
struct Symbolic {
  std::vector<int> position, a_offsets, a_rows, l_offsets, l_rows;
};

Symbolic analyse(const Graph& graph, const std::vector<int>& order) {
  const int n = static_cast<int>(graph.size());
  Symbolic s;
  s.position.assign(n, 0);
  for (int k = 0; k < n; ++k) s.position[order[k]] = k;
  std::vector<std::vector<int>> lower(n);
  for (int i = 0; i < n; ++i) {
    for (int j : graph[i]) {
      const int r = s.position[i], c = s.position[j];
      if (r > c) lower[c].push_back(r);
    }
  }
  s.a_offsets.assign(1, 0);
  for (int k = 0; k < n; ++k) {
    std::sort(lower[k].begin(), lower[k].end());
    lower[k].erase(std::unique(lower[k].begin(), lower[k].end()), lower[k].end());
    s.a_rows.push_back(k);
    s.a_rows.insert(s.a_rows.end(), lower[k].begin(), lower[k].end());
    s.a_offsets.push_back(static_cast<int>(s.a_rows.size()));
  }
  std::vector<std::vector<int>> children(n);
  std::vector<int> mark(n, -1), column;
  s.l_offsets.assign(1, 0);
  for (int k = 0; k < n; ++k) {
    column.assign(1, k);
    mark[k] = k;
    auto take = [&](int r) {
      if (r > k && mark[r] != k) {
        mark[r] = k;
        column.push_back(r);
      }
    };
    for (int p = s.a_offsets[k] + 1; p < s.a_offsets[k + 1]; ++p) take(s.a_rows[p]);
    for (int c : children[k]) {
      for (int p = s.l_offsets[c] + 1; p < s.l_offsets[c + 1]; ++p) take(s.l_rows[p]);
    }
    std::sort(column.begin() + 1, column.end());
    if (column.size() > 1) children[column[1]].push_back(k);
    s.l_rows.insert(s.l_rows.end(), column.begin(), column.end());
    s.l_offsets.push_back(static_cast<int>(s.l_rows.size()));
    std::vector<int>().swap(children[k]);
  }
  return s;
}

}  // namespace

BlockPattern::BlockPattern(const Graph& neighbours) {
  Symbolic best = analyse(neighbours, minimum_degree_order(neighbours));
  position = std::move(best.position);
  a_offsets = std::move(best.a_offsets);
  a_rows = std::move(best.a_rows);
  l_offsets = std::move(best.l_offsets);
  l_rows = std::move(best.l_rows);
  diagonal_slot.assign(position.size(), 0);
  for (std::size_t i = 0; i < position.size(); ++i) diagonal_slot[i] = a_offsets[position[i]];
}

std::pair<int, bool> BlockPattern::off_diagonal_slot(int i, int j) const {
  int r = position[i], c = position[j];
  const bool transposed = r < c;
  if (transposed) std::swap(r, c);
  const auto begin = a_rows.begin() + a_offsets[c] + 1, end = a_rows.begin() + a_offsets[c + 1];
  return {static_cast<int>(std::lower_bound(begin, end, r) - a_rows.begin()), transposed};
}

BlockCholesky::BlockCholesky(std::shared_ptr<const BlockPattern> pattern)
    : pattern_(std::move(pattern)),
      values_(pattern_->a_rows.size(), Block::Zero()),
      l_values_(pattern_->l_rows.size(), Block::Zero()) {}

void BlockCholesky::clear() { std::fill(values_.begin(), values_.end(), Block::Zero()); }

bool BlockCholesky::factorize() {
  const BlockPattern& s = *pattern_;
  const int n = s.size();
  // Left-looking: column k gathers the updates of every earlier column j with L(k, j) != 0. Each
  // column j sits in the list of the row it will update next (next[j] walks down its rows).
  std::vector<Block> work(n, Block::Zero());
  std::vector<int> next(n), head(n, -1), link(n, -1);
  auto enlist = [&](int j) {
    if (++next[j] < s.l_offsets[j + 1]) {
      const int row = s.l_rows[next[j]];
      link[j] = head[row];
      head[row] = j;
    }
  };
  for (int k = 0; k < n; ++k) {
    for (int p = s.a_offsets[k]; p < s.a_offsets[k + 1]; ++p) work[s.a_rows[p]] = values_[p];
    for (int j = head[k]; j >= 0;) {
      const int following = link[j];
      const int p = next[j];  // the entry L(k, j)
      const Block ljk = l_values_[p].transpose();
      for (int q = p; q < s.l_offsets[j + 1]; ++q) work[s.l_rows[q]].noalias() -= l_values_[q] * ljk;
      enlist(j);
      j = following;
    }
    const Eigen::LLT<Block> diagonal(work[k]);
    if (diagonal.info() != Eigen::Success || !(diagonal.matrixLLT().diagonal().array() > 0.0).all()) return false;
    const int begin = s.l_offsets[k], end = s.l_offsets[k + 1];
    l_values_[begin] = diagonal.matrixL();
    const Block inverse_transpose = l_values_[begin].inverse().transpose();
    for (int p = begin + 1; p < end; ++p) {
      l_values_[p] = work[s.l_rows[p]] * inverse_transpose;
      work[s.l_rows[p]].setZero();
    }
    work[k].setZero();
    next[k] = begin;
    enlist(k);
  }
  return true;
}

BlockCholesky::Rhs BlockCholesky::solve(const Rhs& rhs) const {
  const BlockPattern& s = *pattern_;
  const int n = s.size();
  std::vector<Block> x(n);
  for (int i = 0; i < n; ++i) x[s.position[i]] = rhs.middleRows<3>(3 * i);
  for (int k = 0; k < n; ++k) {  // L y = b
    x[k] = l_values_[s.l_offsets[k]].triangularView<Eigen::Lower>().solve(x[k]);
    for (int p = s.l_offsets[k] + 1; p < s.l_offsets[k + 1]; ++p) x[s.l_rows[p]].noalias() -= l_values_[p] * x[k];
  }
  for (int k = n - 1; k >= 0; --k) {  // L^T x = y
    for (int p = s.l_offsets[k] + 1; p < s.l_offsets[k + 1]; ++p) x[k].noalias() -= l_values_[p].transpose() * x[s.l_rows[p]];
    x[k] = l_values_[s.l_offsets[k]].transpose().triangularView<Eigen::Upper>().solve(x[k]);
  }
  Rhs out(3 * n, 3);
  for (int i = 0; i < n; ++i) out.middleRows<3>(3 * i) = x[s.position[i]];
  return out;
}

}  // namespace shape_manifold::detail
