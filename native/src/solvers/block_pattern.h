#pragma once
// The symbolic analysis of a sparse symmetric matrix made of 3 x 3 blocks, for BlockCholesky: the
// fill-reducing order of the block rows, the structure of the factor L, and its partition into
// supernodes (runs of columns with one row structure, stored as dense panels so that the numeric
// factorisation runs on dense kernels). Depends on the pattern only: analysed once per topology and
// shared by every factorisation of matrices with that pattern. Internal.

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

namespace shape_manifold::detail {

struct BlockPattern {
  // `neighbours`: for each of n block rows, the other block columns it couples to (symmetric lists).
  explicit BlockPattern(const std::vector<std::vector<int>>& neighbours);

  int size() const { return static_cast<int>(position.size()); }
  // Slot of block A(i, j) for neighbours i != j, and whether it is stored transposed (as A(j, i)).
  std::pair<int, bool> off_diagonal_slot(int i, int j) const;
  // First scalar of block column c of supernode s in the factor: before it, block columns 0 .. c - 1
  // of 3 (row count - c') x 3 scalars each.
  std::size_t column_offset(int s, int c) const {
    const Supernode& node = supernodes[s];
    const std::size_t r = node.rows_end - node.rows_begin, k = c;
    return node.values_begin + 9 * (k * r - k * (k - 1) / 2);
  }

  // Columns [first_column, end_column) of L (in elimination order) with the block rows
  // rows[rows_begin, rows_end), its own columns first; stored from scalar values_begin of the factor
  // by block columns, each column-major from its diagonal block down (see column_offset). It receives
  // updates[updates_begin, updates_end).
  struct Supernode {
    int first_column, end_column;
    int rows_begin, rows_end;
    std::size_t values_begin;
    int updates_begin, updates_end;
    int column_count() const { return end_column - first_column; }
    int row_count() const { return rows_end - rows_begin; }
  };
  // Supernode `source`'s rows[rows_begin, rows_end) lie in the columns of the receiving supernode:
  // it subtracts L(rows_begin.., source) L(rows_begin..rows_end, source)^T from them.
  struct Update {
    int source, rows_begin, rows_end;
  };

  std::vector<int> position;           // elimination step of each original block row
  std::vector<int> a_offsets, a_rows;  // lower triangle of the permuted A by columns (CSC)
  std::vector<int> diagonal_slot;      // slot of each original row's diagonal block in A
  std::vector<Supernode> supernodes;   // in elimination order
  std::vector<int> rows;               // block rows of the supernodes
  std::vector<Update> updates;         // grouped by receiving supernode, sources in order
  std::size_t factor_size = 0;         // scalars of all panels
  // Two sets of disjoint subtrees of the supernodal tree (runs [first, end) of supernodes, a subtree
  // being a run in postorder), of about equal work, that two threads can factor independently; and
  // the remaining supernodes, their ancestors, in order, to factor after them.
  std::array<std::vector<std::pair<int, int>>, 2> subtrees;
  std::vector<int> ancestors;
};

}  // namespace shape_manifold::detail
