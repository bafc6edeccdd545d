#pragma once
// Sparse Cholesky factorisation A = L L^T of a symmetric positive definite matrix made of 3 x 3 blocks,
// for the frame solve: working on whole blocks with fixed-size kernels is several times faster than a
// scalar simplicial factorisation of the same matrix. The pattern (fill-reducing order, elimination
// tree, structure of L) is analysed once; each factorize() only redoes the numbers. Internal.

#include <Eigen/Core>

#include <array>
#include <vector>

namespace shape_manifold::detail {

class BlockCholesky {
 public:
  using Block = Eigen::Matrix3d;
  using Rhs = Eigen::Matrix<double, Eigen::Dynamic, 3>;  // 3n x 3

  // `neighbours`: for each of n block rows, the other block columns it couples to (symmetric lists).
  explicit BlockCholesky(const std::vector<std::vector<int>>& neighbours);

  // Where the numbers of A go: the diagonal block of row i is block(diagonal_slot(i)); the block
  // (i, j), i != j, of the lower triangle of the permuted matrix is stored once, see off_diagonal_slot().
  int diagonal_slot(int i) const { return diagonal_slot_[i]; }
  // Slot of block A(i, j) for neighbours i != j, and whether it is stored transposed (as A(j, i)).
  std::pair<int, bool> off_diagonal_slot(int i, int j) const;

  // Blocks of A, to be filled before factorize(); sized on construction, zeroed by clear().
  std::vector<Block>& values() { return values_; }
  void clear();

  // Numeric factorisation of the values now in place. Returns false if A is not positive definite.
  bool factorize();
  // Solves A X = B for 3n x 3 right-hand sides (block row i in rows 3i .. 3i + 2).
  Rhs solve(const Rhs& rhs) const;

  int size() const { return static_cast<int>(diagonal_slot_.size()); }

 private:
  std::vector<int> order_, position_;  // order_[k]: original row eliminated k-th; position_ its inverse
  // Lower triangle of the permuted A, by columns (CSC over blocks).
  std::vector<int> a_offsets_, a_rows_;
  std::vector<int> diagonal_slot_;
  std::vector<Block> values_;
  // Structure and numbers of L, by columns; each column starts with its diagonal block.
  std::vector<int> l_offsets_, l_rows_;
  std::vector<Block> l_values_;
};

}  // namespace shape_manifold::detail
