#include "block_cholesky.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>

#include <algorithm>

namespace shape_manifold::detail {

BlockCholesky::BlockCholesky(const std::vector<std::vector<int>>& neighbours) {
  const int n = static_cast<int>(neighbours.size());
  // Fill-reducing order of the block graph (approximate minimum degree).
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i) {
    entries.emplace_back(i, i, 1.0);
    for (int j : neighbours[i]) entries.emplace_back(i, j, 1.0);
  }
  Eigen::SparseMatrix<double> pattern(n, n);
  pattern.setFromTriplets(entries.begin(), entries.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> permutation;
  Eigen::AMDOrdering<int>()(pattern, permutation);
  order_.assign(permutation.indices().data(), permutation.indices().data() + n);
  position_.assign(n, 0);
  for (int k = 0; k < n; ++k) position_[order_[k]] = k;

  // Lower triangle of the permuted matrix by columns: column k holds rows > k.
  std::vector<std::vector<int>> lower(n);
  for (int i = 0; i < n; ++i) {
    for (int j : neighbours[i]) {
      const int r = position_[i], c = position_[j];
      if (r > c) lower[c].push_back(r);
    }
  }
  a_offsets_.assign(1, 0);
  diagonal_slot_.assign(n, 0);
  for (int k = 0; k < n; ++k) {
    std::sort(lower[k].begin(), lower[k].end());
    lower[k].erase(std::unique(lower[k].begin(), lower[k].end()), lower[k].end());
    diagonal_slot_[order_[k]] = static_cast<int>(a_rows_.size());
    a_rows_.push_back(k);
    a_rows_.insert(a_rows_.end(), lower[k].begin(), lower[k].end());
    a_offsets_.push_back(static_cast<int>(a_rows_.size()));
  }
  values_.assign(a_rows_.size(), Block::Zero());

  // Symbolic factorisation: column k of L holds the rows of A's column k and of its children's
  // columns in the elimination tree, below k; its parent is its first row below the diagonal.
  std::vector<std::vector<int>> children(n);
  std::vector<int> mark(n, -1);
  l_offsets_.assign(1, 0);
  std::vector<int> column;
  for (int k = 0; k < n; ++k) {
    column.assign(1, k);
    mark[k] = k;
    auto take = [&](int r) {
      if (r > k && mark[r] != k) {
        mark[r] = k;
        column.push_back(r);
      }
    };
    for (int p = a_offsets_[k] + 1; p < a_offsets_[k + 1]; ++p) take(a_rows_[p]);
    for (int c : children[k]) {
      for (int p = l_offsets_[c] + 1; p < l_offsets_[c + 1]; ++p) take(l_rows_[p]);
    }
    std::sort(column.begin() + 1, column.end());
    if (column.size() > 1) children[column[1]].push_back(k);
    l_rows_.insert(l_rows_.end(), column.begin(), column.end());
    l_offsets_.push_back(static_cast<int>(l_rows_.size()));
  }
  l_values_.assign(l_rows_.size(), Block::Zero());
}

std::pair<int, bool> BlockCholesky::off_diagonal_slot(int i, int j) const {
  int r = position_[i], c = position_[j];
  const bool transposed = r < c;
  if (transposed) std::swap(r, c);
  const auto begin = a_rows_.begin() + a_offsets_[c] + 1, end = a_rows_.begin() + a_offsets_[c + 1];
  return {static_cast<int>(std::lower_bound(begin, end, r) - a_rows_.begin()), transposed};
}

void BlockCholesky::clear() { std::fill(values_.begin(), values_.end(), Block::Zero()); }

bool BlockCholesky::factorize() {
  const int n = size();
  // Left-looking: column k gathers the updates of every earlier column j with L(k, j) != 0. Each
  // column j sits in the list of the row it will update next (next_[j] walks down its rows).
  std::vector<Block> work(n, Block::Zero());
  std::vector<int> next(n), head(n, -1), link(n, -1);
  for (int k = 0; k < n; ++k) {
    for (int p = a_offsets_[k]; p < a_offsets_[k + 1]; ++p) work[a_rows_[p]] = values_[p];
    for (int j = head[k]; j >= 0;) {
      const int following = link[j];
      const int p = next[j];  // the entry L(k, j)
      const Block ljk = l_values_[p].transpose();
      for (int q = p; q < l_offsets_[j + 1]; ++q) work[l_rows_[q]].noalias() -= l_values_[q] * ljk;
      if (++next[j] < l_offsets_[j + 1]) {
        const int row = l_rows_[next[j]];
        link[j] = head[row];
        head[row] = j;
      }
      j = following;
    }
    const Eigen::LLT<Block> diagonal(work[k]);
    if (diagonal.info() != Eigen::Success || !(diagonal.matrixLLT().diagonal().array() > 0.0).all()) return false;
    const int begin = l_offsets_[k], end = l_offsets_[k + 1];
    l_values_[begin] = diagonal.matrixL();
    const Block inverse_transpose = l_values_[begin].inverse().transpose();
    for (int p = begin + 1; p < end; ++p) {
      l_values_[p] = work[l_rows_[p]] * inverse_transpose;
      work[l_rows_[p]].setZero();
    }
    work[k].setZero();
    if (begin + 1 < end) {
      next[k] = begin + 1;
      const int row = l_rows_[begin + 1];
      link[k] = head[row];
      head[row] = k;
    }
  }
  return true;
}

BlockCholesky::Rhs BlockCholesky::solve(const Rhs& rhs) const {
  const int n = size();
  std::vector<Block> x(n);
  for (int i = 0; i < n; ++i) x[position_[i]] = rhs.middleRows<3>(3 * i);
  for (int k = 0; k < n; ++k) {  // L y = b
    x[k] = l_values_[l_offsets_[k]].triangularView<Eigen::Lower>().solve(x[k]);
    for (int p = l_offsets_[k] + 1; p < l_offsets_[k + 1]; ++p) x[l_rows_[p]].noalias() -= l_values_[p] * x[k];
  }
  for (int k = n - 1; k >= 0; --k) {  // L^T x = y
    for (int p = l_offsets_[k] + 1; p < l_offsets_[k + 1]; ++p) x[k].noalias() -= l_values_[p].transpose() * x[l_rows_[p]];
    x[k] = l_values_[l_offsets_[k]].transpose().triangularView<Eigen::Upper>().solve(x[k]);
  }
  Rhs out(3 * n, 3);
  for (int i = 0; i < n; ++i) out.middleRows<3>(3 * i) = x[position_[i]];
  return out;
}

}  // namespace shape_manifold::detail
