#include "solvers/block_cholesky.h"

#include "block_graphs.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <memory>

namespace shape_manifold::test {
namespace {

using detail::BlockCholesky;
using detail::BlockPattern;

// Fills the blocks of A the way the frame and shell solves do.
void fill(const Graph& graph, const Eigen::MatrixXd& a, BlockCholesky& cholesky) {
  cholesky.clear();
  std::vector<BlockCholesky::Block>& values = cholesky.values();
  for (std::size_t i = 0; i < graph.size(); ++i) {
    values[cholesky.pattern().diagonal_slot[i]] = a.block<3, 3>(3 * i, 3 * i);
    for (int j : graph[i]) {
      if (j == static_cast<int>(i)) continue;
      const auto [slot, transposed] = cholesky.pattern().off_diagonal_slot(static_cast<int>(i), j);
      values[slot] = transposed ? a.block<3, 3>(3 * j, 3 * i) : a.block<3, 3>(3 * i, 3 * j);
    }
  }
}

// The supernodal factorisation against Eigen's dense LLT, twice on one pattern (refactorisation).
TEST(BlockCholesky, SolvesLikeTheDenseFactorisation) {
  std::mt19937 random(5);
  for (const NamedGraph& family : block_graph_families()) {
    BlockCholesky cholesky(std::make_shared<const BlockPattern>(family.graph));
    for (int round = 0; round < 2; ++round) {
      const Eigen::MatrixXd a = random_spd_blocks(family.graph, random);
      fill(family.graph, a, cholesky);
      ASSERT_TRUE(cholesky.factorize(2)) << family.name;
      const BlockCholesky::Rhs b = BlockCholesky::Rhs::Random(a.rows(), 3);
      const Eigen::MatrixXd expected = a.llt().solve(b);
      EXPECT_LT((cholesky.solve(b) - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff()) << family.name;
      for (int c = 0; c < 3; ++c) {
        const Eigen::VectorXd column = cholesky.solve_vector(b.col(c));
        EXPECT_LT((column - expected.col(c)).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff()) << family.name;
      }
    }
  }
}

// The two subtree sets factored side by side give the serial factor's bits.
TEST(BlockCholesky, TwoThreadsGiveTheSameBitsAsOne) {
  std::mt19937 random(13);
  for (const NamedGraph& family : block_graph_families()) {
    const Eigen::MatrixXd a = random_spd_blocks(family.graph, random);
    const auto pattern = std::make_shared<const BlockPattern>(family.graph);
    BlockCholesky one(pattern), two(pattern);
    fill(family.graph, a, one);
    fill(family.graph, a, two);
    ASSERT_TRUE(one.factorize(1) && two.factorize(2)) << family.name;
    const BlockCholesky::Rhs b = BlockCholesky::Rhs::Random(a.rows(), 3);
    EXPECT_TRUE(one.solve(b) == two.solve(b)) << family.name;
  }
}

TEST(BlockCholesky, RejectsAnIndefiniteMatrix) {
  std::mt19937 random(9);
  for (const NamedGraph& family : block_graph_families()) {
    Eigen::MatrixXd a = random_spd_blocks(family.graph, random);
    const int last = static_cast<int>(a.rows()) - 1;
    a(last, last) = -a(last, last);
    BlockCholesky cholesky(std::make_shared<const BlockPattern>(family.graph));
    fill(family.graph, a, cholesky);
    EXPECT_FALSE(cholesky.factorize(1)) << family.name;
    EXPECT_FALSE(cholesky.factorize(2)) << family.name;
  }
}

}  // namespace
}  // namespace shape_manifold::test
