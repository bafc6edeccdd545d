#pragma once
// Sparse Cholesky factorisation A = L L^T of a symmetric positive definite matrix made of 3 x 3 blocks,
// for the frame and shell solves. Supernodal and left-looking: each supernode of L is a dense panel
// that gathers the updates of the supernodes below it in the tree and then factors itself, all
// through one dense kernel (strip_product.h), so that the work runs in cache-friendly dense strips
// rather than block by block. The pattern (BlockPattern) is analysed once and shared; each
// factorize() only redoes the numbers. Internal.

#include "solvers/block_pattern.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <vector>

namespace shape_manifold::detail {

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
  // A itself, from the blocks now in values() (factorize() leaves them in place), as a scalar sparse
  // matrix in the original row order with both triangles: the same system for another solver, for
  // the tests and for the solver comparison benchmark.
  Eigen::SparseMatrix<double> matrix() const;

  // Numeric factorisation of the values now in place. Returns false if A is not positive definite.
  // threads: 1, or 2 for the pattern's two subtree sets side by side, then their ancestors. The
  // result is the same to the bit: every supernode takes its updates in the same order.
  bool factorize(int threads);
  // Solves A X = B for 3n x 3 right-hand sides (block row i in rows 3i .. 3i + 2).
  Rhs solve(const Rhs& rhs) const;
  // Solves A x = b for one right-hand side of 3n entries, at a third of the work of three columns.
  Eigen::VectorXd solve_vector(const Eigen::VectorXd& rhs) const;

 private:
  // solve() for right-hand sides of `Columns` columns.
  template <int Columns>
  Eigen::Matrix<double, Eigen::Dynamic, Columns> solve_columns(const Eigen::Matrix<double, Eigen::Dynamic, Columns>& rhs) const;

  using BlockMap = Eigen::Map<Block, 0, Eigen::OuterStride<>>;
  using ConstBlockMap = Eigen::Map<const Block, 0, Eigen::OuterStride<>>;
  // Scratch of one factorisation: the local row of each block row in the current supernode, a strip's
  // column pointers, and one strip product.
  struct Scratch {
    std::vector<int> local;
    std::vector<const double*> columns;
    std::vector<double> product;
  };

  // Block column c of supernode s: its block rows from the c-th down, column-major (the panels are
  // packed: the zero blocks above each diagonal are not stored).
  double* column(int s, int c);
  const double* column(int s, int c) const;
  Scratch scratch() const;  // sized for the pattern's largest supernode
  bool factorize_run(int first, int end, Scratch& scratch);
  bool factorize_supernode(int s, Scratch& scratch);
  void assemble(int s, const std::vector<int>& local);
  void apply(const BlockPattern::Update& update, int s, Scratch& scratch);
  bool factor_columns(int s, Scratch& scratch);

  std::shared_ptr<const BlockPattern> pattern_;
  std::vector<Block> values_;
  std::vector<double> factor_;
};

}  // namespace shape_manifold::detail
