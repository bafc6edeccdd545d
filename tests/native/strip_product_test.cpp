#include "strip_product.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <vector>

namespace shape_manifold::detail {
namespace {

// Both routes (the vector kernel this machine runs and the portable loop) against Eigen's product, over heights around the kernel's 8-row steps and depths from one block,
// the columns taken at scattered places of a matrix as in the packed panels.
TEST(StripProduct, MatchesTheDenseProduct) {
  std::srand(7);
  for (int rows : {3, 7, 8, 9, 16, 21, 45}) {
    for (int depth : {1, 3, 6, 13}) {
      const Eigen::MatrixXd source = Eigen::MatrixXd::Random(rows + 2 * depth, depth);
      Eigen::MatrixXd a(rows, depth);
      std::vector<const double*> columns(depth);
      for (int p = 0; p < depth; ++p) {
        columns[p] = source.col(p).data() + 2 * p;  // each column at its own offset
        a.col(p) = source.col(p).segment(2 * p, rows);
      }
      Eigen::MatrixXd out(rows, 3), portable(rows, 3);
      strip_product(columns.data(), rows, depth, out.data());
      strip_product_scalar(columns.data(), rows, depth, portable.data());
      const Eigen::MatrixXd expected = a * a.topRows(3).transpose();
      EXPECT_LT((out - expected).cwiseAbs().maxCoeff(), 1e-13) << rows << " rows, depth " << depth;
      EXPECT_LT((portable - expected).cwiseAbs().maxCoeff(), 1e-13) << "portable: " << rows << " rows, depth " << depth;
    }
  }
}

}  // namespace
}  // namespace shape_manifold::detail
