#include "strip_product.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

namespace shape_manifold::detail {
namespace {

// Against Eigen's product, over heights around the kernel's 8-row steps and depths from one block.
TEST(StripProduct, MatchesTheDenseProduct) {
  std::srand(7);
  for (int rows : {1, 3, 7, 8, 9, 16, 21, 45}) {
    for (int depth : {1, 3, 6, 13}) {
      const int lda = rows + 5;
      const Eigen::MatrixXd panel = Eigen::MatrixXd::Random(lda, depth);
      const int top = 2;  // B: rows top .. top + 2 of the panel, A: rows from top
      const int height = std::min(rows, lda - top);
      Eigen::MatrixXd out(height, 3);
      strip_product(panel.data() + top, lda, height, depth, panel.data() + top, out.data());
      const Eigen::MatrixXd expected = panel.middleRows(top, height) * panel.middleRows(top, 3).transpose();
      EXPECT_LT((out - expected).cwiseAbs().maxCoeff(), 1e-13) << rows << " rows, depth " << depth;
    }
  }
}

}  // namespace
}  // namespace shape_manifold::detail
