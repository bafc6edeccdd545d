#include "block_cholesky.h"

#include "strip_product.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <utility>

namespace shape_manifold::detail {

BlockCholesky::BlockCholesky(std::shared_ptr<const BlockPattern> pattern)
    : pattern_(std::move(pattern)), values_(pattern_->a_rows.size(), Block::Zero()), factor_(pattern_->factor_size) {}

void BlockCholesky::clear() { std::fill(values_.begin(), values_.end(), Block::Zero()); }

BlockCholesky::Panel BlockCholesky::panel(int s) {
  const BlockPattern::Supernode& node = pattern_->supernodes[s];
  return Panel(factor_.data() + node.values_begin, 3 * node.row_count(), 3 * node.column_count());
}

BlockCholesky::ConstPanel BlockCholesky::panel(int s) const {
  const BlockPattern::Supernode& node = pattern_->supernodes[s];
  return ConstPanel(factor_.data() + node.values_begin, 3 * node.row_count(), 3 * node.column_count());
}

bool BlockCholesky::factorize() {
  int tallest = 0;
  for (const BlockPattern::Supernode& node : pattern_->supernodes) tallest = std::max(tallest, node.row_count());
  Scratch scratch{std::vector<int>(pattern_->size()), std::vector<double>(9 * static_cast<std::size_t>(tallest))};
  for (std::size_t s = 0; s < pattern_->supernodes.size(); ++s) {
    if (!factorize_supernode(static_cast<int>(s), scratch)) return false;
  }
  return true;
}

bool BlockCholesky::factorize_supernode(int s, Scratch& scratch) {
  const BlockPattern& p = *pattern_;
  const BlockPattern::Supernode& node = p.supernodes[s];
  for (int q = node.rows_begin; q < node.rows_end; ++q) scratch.local[p.rows[q]] = q - node.rows_begin;
  assemble(s, scratch.local);
  for (int u = node.updates_begin; u < node.updates_end; ++u) apply(p.updates[u], s, scratch);
  return factor_panel(panel(s), scratch);
}

bool BlockCholesky::factor_panel(Panel l, Scratch& scratch) {
  // Left-looking by block columns inside the panel, on the same kernel as the updates: column j takes
  // the products of the columns left of it, then is divided by its own diagonal block.
  const int ld = static_cast<int>(l.rows());
  for (int j = 0; j < l.cols(); j += 3) {
    const int height = ld - j;
    if (j > 0) {
      strip_product(l.data() + j, ld, height, j, l.data() + j, scratch.product.data());
      l.block(j, j, height, 3) -= ConstPanel(scratch.product.data(), height, 3);
    }
    const Eigen::LLT<Block> diagonal(l.block<3, 3>(j, j));
    if (diagonal.info() != Eigen::Success || !(diagonal.matrixLLT().diagonal().array() > 0.0).all()) return false;
    const Block lower = diagonal.matrixL();
    l.block<3, 3>(j, j) = lower;
    const Block inverse_transpose = lower.inverse().transpose();
    for (int i = j + 3; i < ld; i += 3) {  // fixed-size products: a dynamic one would go through GEMM
      const Block scaled = l.block<3, 3>(i, j) * inverse_transpose;
      l.block<3, 3>(i, j) = scaled;
    }
  }
  return true;
}

void BlockCholesky::assemble(int s, const std::vector<int>& local) {
  const BlockPattern& p = *pattern_;
  const BlockPattern::Supernode& node = p.supernodes[s];
  Panel l = panel(s);
  l.setZero();
  for (int k = node.first_column; k < node.end_column; ++k) {
    const int column = 3 * (k - node.first_column);
    for (int q = p.a_offsets[k]; q < p.a_offsets[k + 1]; ++q) l.block<3, 3>(3 * local[p.a_rows[q]], column) = values_[q];
  }
}

void BlockCholesky::apply(const BlockPattern::Update& update, int s, Scratch& scratch) {
  const BlockPattern& p = *pattern_;
  const BlockPattern::Supernode& source = p.supernodes[update.source];
  const int top = update.rows_begin - source.rows_begin;
  const int height = source.rows_end - update.rows_begin, width = update.rows_end - update.rows_begin;
  const ConstPanel l = std::as_const(*this).panel(update.source);
  Panel target = panel(s);
  const int first = p.supernodes[s].first_column;
  const int* rows = p.rows.data() + update.rows_begin;
  for (int j = 0; j < width; ++j) {
    // Block column rows[j] of the target receives L(rows[i], source) L(rows[j], source)^T for i >= j
    // (the lower part).
    const double* strip_top = l.data() + 3 * (top + j);
    const int strip_rows = 3 * (height - j);
    strip_product(strip_top, static_cast<int>(l.rows()), strip_rows, static_cast<int>(l.cols()), strip_top, scratch.product.data());
    const ConstPanel strip(scratch.product.data(), strip_rows, 3);
    const int column = 3 * (rows[j] - first);
    for (int i = j; i < height; ++i) target.block<3, 3>(3 * scratch.local[rows[i]], column) -= strip.block<3, 3>(3 * (i - j), 0);
  }
}

BlockCholesky::Rhs BlockCholesky::solve(const Rhs& rhs) const {
  // Block by block with fixed-size kernels: the panels' dynamic products cost more on thin blocks.
  const BlockPattern& p = *pattern_;
  const int n = p.size();
  std::vector<Block> x(n);
  for (int i = 0; i < n; ++i) x[p.position[i]] = rhs.middleRows<3>(3 * i);
  for (std::size_t s = 0; s < p.supernodes.size(); ++s) {  // L y = b
    const BlockPattern::Supernode& node = p.supernodes[s];
    const ConstPanel l = panel(static_cast<int>(s));
    for (int c = 0; c < node.column_count(); ++c) {
      Block& xc = x[node.first_column + c];
      xc = l.block<3, 3>(3 * c, 3 * c).triangularView<Eigen::Lower>().solve(xc);
      for (int i = c + 1; i < node.row_count(); ++i) x[p.rows[node.rows_begin + i]].noalias() -= l.block<3, 3>(3 * i, 3 * c) * xc;
    }
  }
  for (std::size_t s = p.supernodes.size(); s-- > 0;) {  // L^T x = y
    const BlockPattern::Supernode& node = p.supernodes[s];
    const ConstPanel l = panel(static_cast<int>(s));
    for (int c = node.column_count() - 1; c >= 0; --c) {
      Block& xc = x[node.first_column + c];
      for (int i = c + 1; i < node.row_count(); ++i) xc.noalias() -= l.block<3, 3>(3 * i, 3 * c).transpose() * x[p.rows[node.rows_begin + i]];
      xc = l.block<3, 3>(3 * c, 3 * c).transpose().triangularView<Eigen::Upper>().solve(xc);
    }
  }
  Rhs out(3 * n, 3);
  for (int i = 0; i < n; ++i) out.middleRows<3>(3 * i) = x[p.position[i]];
  return out;
}

}  // namespace shape_manifold::detail
