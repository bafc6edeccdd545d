#include "solvers/block_cholesky.h"

#include "solvers/strip_product.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <atomic>
#include <thread>
#include <utility>

namespace shape_manifold::detail {
namespace {

using Supernode = BlockPattern::Supernode;

// Scalar rows of block column c of a supernode: its leading dimension.
int height(const Supernode& node, int c) { return 3 * (node.row_count() - c); }

}  // namespace

BlockCholesky::BlockCholesky(std::shared_ptr<const BlockPattern> pattern)
    : pattern_(std::move(pattern)), values_(pattern_->a_rows.size(), Block::Zero()), factor_(pattern_->factor_size) {}

void BlockCholesky::clear() { std::fill(values_.begin(), values_.end(), Block::Zero()); }

Eigen::SparseMatrix<double> BlockCholesky::matrix() const {
  const BlockPattern& p = *pattern_;
  std::vector<int> original(p.size());  // block row at each elimination step
  for (int i = 0; i < p.size(); ++i) original[p.position[i]] = i;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(18 * values_.size());
  for (int k = 0; k < p.size(); ++k) {
    for (int q = p.a_offsets[k]; q < p.a_offsets[k + 1]; ++q) {
      // Slot q holds A(i, j), i eliminated at or after j; its mirror A(j, i) = A(i, j)^T is not stored.
      const int i = original[p.a_rows[q]], j = original[k];
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          entries.emplace_back(3 * i + a, 3 * j + b, values_[q](a, b));
          if (i != j) entries.emplace_back(3 * j + b, 3 * i + a, values_[q](a, b));
        }
      }
    }
  }
  Eigen::SparseMatrix<double> a(3 * p.size(), 3 * p.size());
  a.setFromTriplets(entries.begin(), entries.end());
  return a;
}

double* BlockCholesky::column(int s, int c) { return factor_.data() + pattern_->column_offset(s, c); }

const double* BlockCholesky::column(int s, int c) const { return factor_.data() + pattern_->column_offset(s, c); }

BlockCholesky::Scratch BlockCholesky::scratch() const {
  int tallest = 0, widest = 0;
  for (const Supernode& node : pattern_->supernodes) {
    tallest = std::max(tallest, node.row_count());
    widest = std::max(widest, node.column_count());
  }
  return Scratch{std::vector<int>(pattern_->size()), std::vector<const double*>(3 * static_cast<std::size_t>(widest)),
                 std::vector<double>(9 * static_cast<std::size_t>(tallest))};
}

bool BlockCholesky::factorize(int threads) {
  const BlockPattern& p = *pattern_;
  if (threads <= 1 || p.subtrees[1].empty()) {
    Scratch serial = scratch();
    return factorize_run(0, static_cast<int>(p.supernodes.size()), serial);
  }
  std::atomic<bool> definite{true};
  auto subtrees = [&](int bin) {
    Scratch own = scratch();
    for (const auto& [first, end] : p.subtrees[bin]) {
      if (!definite || !factorize_run(first, end, own)) definite = false;
    }
  };
  std::thread helper(subtrees, 1);
  subtrees(0);
  helper.join();
  if (!definite) return false;
  Scratch serial = scratch();
  for (int s : p.ancestors) {
    if (!factorize_supernode(s, serial)) return false;
  }
  return true;
}

bool BlockCholesky::factorize_run(int first, int end, Scratch& scratch) {
  for (int s = first; s < end; ++s) {
    if (!factorize_supernode(s, scratch)) return false;
  }
  return true;
}

bool BlockCholesky::factorize_supernode(int s, Scratch& scratch) {
  const BlockPattern& p = *pattern_;
  const Supernode& node = p.supernodes[s];
  for (int q = node.rows_begin; q < node.rows_end; ++q) scratch.local[p.rows[q]] = q - node.rows_begin;
  assemble(s, scratch.local);
  for (int u = node.updates_begin; u < node.updates_end; ++u) apply(p.updates[u], s, scratch);
  return factor_columns(s, scratch);
}

void BlockCholesky::assemble(int s, const std::vector<int>& local) {
  const BlockPattern& p = *pattern_;
  const Supernode& node = p.supernodes[s];
  std::fill(factor_.begin() + p.column_offset(s, 0), factor_.begin() + p.column_offset(s, node.column_count()), 0.0);
  for (int c = 0; c < node.column_count(); ++c) {
    const int k = node.first_column + c;
    for (int q = p.a_offsets[k]; q < p.a_offsets[k + 1]; ++q) {
      BlockMap(column(s, c) + 3 * (local[p.a_rows[q]] - c), Eigen::OuterStride<>(height(node, c))) = values_[q];
    }
  }
}

void BlockCholesky::apply(const BlockPattern::Update& update, int s, Scratch& scratch) {
  const BlockPattern& p = *pattern_;
  const Supernode& source = p.supernodes[update.source];
  const Supernode& target = p.supernodes[s];
  const int top = update.rows_begin - source.rows_begin;
  const int strip_height = source.rows_end - update.rows_begin, width = update.rows_end - update.rows_begin;
  const int depth = 3 * source.column_count();
  for (int c = 0; c < source.column_count(); ++c) {
    const double* strip_top = std::as_const(*this).column(update.source, c) + 3 * (top - c);
    for (int k = 0; k < 3; ++k) scratch.columns[3 * c + k] = strip_top + k * height(source, c);
  }
  const int* rows = p.rows.data() + update.rows_begin;
  for (int j = 0; j < width; ++j) {
    // Block column rows[j] of the target receives L(rows[i], source) L(rows[j], source)^T for i >= j
    // (its lower part).
    const int strip_rows = 3 * (strip_height - j);
    strip_product(scratch.columns.data(), strip_rows, depth, scratch.product.data());
    for (int q = 0; q < depth; ++q) scratch.columns[q] += 3;
    const int c = rows[j] - target.first_column;
    double* receiving = column(s, c);
    for (int i = j; i < strip_height; ++i) {
      BlockMap(receiving + 3 * (scratch.local[rows[i]] - c), Eigen::OuterStride<>(height(target, c))) -=
          ConstBlockMap(scratch.product.data() + 3 * (i - j), Eigen::OuterStride<>(strip_rows));
    }
  }
}

bool BlockCholesky::factor_columns(int s, Scratch& scratch) {
  // Left-looking by block columns inside the panel, on the same kernel as the updates: column j takes
  // the products of the columns left of it, then is divided by its own diagonal block.
  const Supernode& node = pattern_->supernodes[s];
  for (int j = 0; j < node.column_count(); ++j) {
    double* own = column(s, j);
    const int ld = height(node, j);
    if (j > 0) {
      for (int c = 0; c < j; ++c) {
        const double* strip_top = std::as_const(*this).column(s, c) + 3 * (j - c);
        for (int k = 0; k < 3; ++k) scratch.columns[3 * c + k] = strip_top + k * height(node, c);
      }
      strip_product(scratch.columns.data(), ld, 3 * j, scratch.product.data());
      for (int q = 0; q < 3 * ld; ++q) own[q] -= scratch.product[q];  // same layout: ld x 3
    }
    BlockMap diagonal(own, Eigen::OuterStride<>(ld));
    const Eigen::LLT<Block> llt(diagonal);
    if (llt.info() != Eigen::Success || !(llt.matrixLLT().diagonal().array() > 0.0).all()) return false;
    const Block lower = llt.matrixL();
    diagonal = lower;
    const Block inverse_transpose = lower.inverse().transpose();
    for (int i = 3; i < ld; i += 3) {
      BlockMap below(own + i, Eigen::OuterStride<>(ld));
      const Block scaled = below * inverse_transpose;
      below = scaled;
    }
  }
  return true;
}

template <int Columns>
Eigen::Matrix<double, Eigen::Dynamic, Columns> BlockCholesky::solve_columns(
    const Eigen::Matrix<double, Eigen::Dynamic, Columns>& rhs) const {
  // Block by block with fixed-size kernels: the right-hand side is at most three columns wide.
  using Segment = Eigen::Matrix<double, 3, Columns>;
  const BlockPattern& p = *pattern_;
  const int n = p.size();
  std::vector<Segment> x(n);
  for (int i = 0; i < n; ++i) x[p.position[i]] = rhs.template middleRows<3>(3 * i);
  for (std::size_t s = 0; s < p.supernodes.size(); ++s) {  // L y = b
    const Supernode& node = p.supernodes[s];
    for (int c = 0; c < node.column_count(); ++c) {
      const double* own = column(static_cast<int>(s), c);
      const Eigen::OuterStride<> ld(height(node, c));
      Segment& xc = x[node.first_column + c];
      xc = ConstBlockMap(own, ld).triangularView<Eigen::Lower>().solve(xc);
      for (int i = c + 1; i < node.row_count(); ++i) x[p.rows[node.rows_begin + i]].noalias() -= ConstBlockMap(own + 3 * (i - c), ld) * xc;
    }
  }
  for (std::size_t s = p.supernodes.size(); s-- > 0;) {  // L^T x = y
    const Supernode& node = p.supernodes[s];
    for (int c = node.column_count() - 1; c >= 0; --c) {
      const double* own = column(static_cast<int>(s), c);
      const Eigen::OuterStride<> ld(height(node, c));
      Segment& xc = x[node.first_column + c];
      for (int i = c + 1; i < node.row_count(); ++i) xc.noalias() -= ConstBlockMap(own + 3 * (i - c), ld).transpose() * x[p.rows[node.rows_begin + i]];
      xc = ConstBlockMap(own, ld).transpose().triangularView<Eigen::Upper>().solve(xc);
    }
  }
  Eigen::Matrix<double, Eigen::Dynamic, Columns> out(3 * n, Columns);
  for (int i = 0; i < n; ++i) out.template middleRows<3>(3 * i) = x[p.position[i]];
  return out;
}

BlockCholesky::Rhs BlockCholesky::solve(const Rhs& rhs) const { return solve_columns<3>(rhs); }

Eigen::VectorXd BlockCholesky::solve_vector(const Eigen::VectorXd& rhs) const { return solve_columns<1>(rhs); }

}  // namespace shape_manifold::detail
