#pragma once
// Sparse Cholesky factorisation A = L L^T of a symmetric positive definite matrix made of 3 x 3 blocks,
// for the frame solve: working on whole blocks with fixed-size kernels is several times faster than a
// scalar simplicial factorisation of the same matrix. The pattern (fill-reducing order, elimination
// tree, structure of L) is analysed once and shared; each factorize() only redoes the numbers. Internal.

#include <Eigen/Core>

#include <memory>
#include <utility>
#include <vector>

namespace shape_manifold::detail {

// The symbolic analysis: which order the block rows are eliminated in and where L has blocks.
struct BlockPattern {
  // `neighbours`: for each of n block rows, the other block columns it couples to (symmetric lists).
  // The order is approximate minimum degree (a level-set nested dissection was tried: on these dual
  // graphs its separators are long and it needed five times the operations).
  explicit BlockPattern(const std::vector<std::vector<int>>& neighbours);

  int size() const { return static_cast<int>(position.size()); }
  // Slot of block A(i, j) for neighbours i != j, and whether it is stored transposed (as A(j, i)).
  std::pair<int, bool> off_diagonal_slot(int i, int j) const;

  std::vector<int> position;                  // elimination step of each original block row
  std::vector<int> a_offsets, a_rows;         // lower triangle of the permuted A by columns (CSC)
  std::vector<int> diagonal_slot;             // slot of each original row's diagonal block in A
  std::vector<int> l_offsets, l_rows;         // structure of L by columns, diagonal block first
};

class BlockCholesky {
 public:
  using Block = Eigen::Matrix3d;
  using Rhs = Eigen::Matrix<double, Eigen::Dynamic, 3>;  // 3n x 3

  explicit BlockCholesky(std::shared_ptr<const BlockPattern> pattern);

  const BlockPattern& pattern() const { return *pattern_; }
  // Blocks of A, to be filled before factorize(): the diagonal block of row i at
  // pattern().diagonal_slot[i], the others at pattern().off_diagonal_slot(i, j). clear() zeroes them.
  std::vector<Block>& values() { return values_; }
  void clear();

  // Numeric factorisation of the values now in place. Returns false if A is not positive definite.
  bool factorize();
  // Solves A X = B for 3n x 3 right-hand sides (block row i in rows 3i .. 3i + 2).
  Rhs solve(const Rhs& rhs) const;

 private:
  std::shared_ptr<const BlockPattern> pattern_;
  std::vector<Block> values_;
  std::vector<Block> l_values_;
};

}  // namespace shape_manifold::detail
