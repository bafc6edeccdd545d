#include "solvers/block_pattern.h"

#include "block_graphs.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>

namespace shape_manifold::test {
namespace {

using detail::BlockPattern;

// The supernodes tile the columns in order, each with its own columns as its first rows, and their
// packed panels tile the factor.
TEST(BlockPattern, SupernodesTileTheColumns) {
  for (const NamedGraph& family : block_graph_families()) {
    const BlockPattern pattern(family.graph);
    int next = 0;
    std::size_t values = 0;
    for (const BlockPattern::Supernode& node : pattern.supernodes) {
      EXPECT_EQ(node.first_column, next) << family.name;
      EXPECT_EQ(node.values_begin, values) << family.name;
      for (int k = 0; k < node.column_count(); ++k) EXPECT_EQ(pattern.rows[node.rows_begin + k], node.first_column + k);
      EXPECT_TRUE(std::is_sorted(pattern.rows.begin() + node.rows_begin, pattern.rows.begin() + node.rows_end));
      next = node.end_column;
      const std::size_t w = node.column_count(), r = node.row_count();
      values += 9 * (w * r - w * (w - 1) / 2);  // the lower trapezoid of blocks, packed
    }
    EXPECT_EQ(next, pattern.size()) << family.name;
    EXPECT_EQ(values, pattern.factor_size) << family.name;
  }
}

// Every nonzero block of the dense Cholesky factor of the permuted matrix lies in a panel.
TEST(BlockPattern, PanelsHoldTheFactor) {
  std::mt19937 random(11);
  for (const NamedGraph& family : block_graph_families()) {
    const BlockPattern pattern(family.graph);
    const int n = pattern.size();
    const Eigen::MatrixXd a = random_spd_blocks(family.graph, random);
    Eigen::MatrixXd permuted(3 * n, 3 * n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) permuted.block<3, 3>(3 * pattern.position[i], 3 * pattern.position[j]) = a.block<3, 3>(3 * i, 3 * j);
    }
    const Eigen::MatrixXd l = permuted.llt().matrixL();
    for (const BlockPattern::Supernode& node : pattern.supernodes) {
      for (int c = node.first_column; c < node.end_column; ++c) {
        for (int r = c; r < n; ++r) {
          const bool held = std::binary_search(pattern.rows.begin() + node.rows_begin, pattern.rows.begin() + node.rows_end, r);
          const double size = l.block<3, 3>(3 * r, 3 * c).norm();
          if (!held) EXPECT_LT(size, 1e-12) << family.name << " L(" << r << ", " << c << ")";
        }
      }
    }
  }
}

// An update's rows lie in the columns of the supernode that receives it, which comes later.
TEST(BlockPattern, UpdatesFallInTheirTargets) {
  for (const NamedGraph& family : block_graph_families()) {
    const BlockPattern pattern(family.graph);
    for (std::size_t s = 0; s < pattern.supernodes.size(); ++s) {
      const BlockPattern::Supernode& node = pattern.supernodes[s];
      for (int u = node.updates_begin; u < node.updates_end; ++u) {
        const BlockPattern::Update& update = pattern.updates[u];
        EXPECT_LT(update.source, static_cast<int>(s));
        for (int q = update.rows_begin; q < update.rows_end; ++q) {
          EXPECT_GE(pattern.rows[q], node.first_column);
          EXPECT_LT(pattern.rows[q], node.end_column);
        }
      }
    }
  }
}

// The two subtree sets and the ancestors cover every supernode once; an ancestor comes after
// everything below it, and the subtrees of one set are independent of the other's.
TEST(BlockPattern, SplitsTheTreeForTwoThreads) {
  for (const NamedGraph& family : block_graph_families()) {
    const BlockPattern pattern(family.graph);
    const int count = static_cast<int>(pattern.supernodes.size());
    std::vector<int> owner(count, -1);  // 0, 1: subtree set; 2: ancestor
    for (int bin = 0; bin < 2; ++bin) {
      for (const auto& [first, end] : pattern.subtrees[bin]) {
        for (int s = first; s < end; ++s) {
          EXPECT_EQ(owner[s], -1) << family.name;
          owner[s] = bin;
        }
      }
    }
    if (family.name == "grid" || family.name == "triangle_dual") EXPECT_FALSE(pattern.subtrees[1].empty()) << family.name;
    for (int s : pattern.ancestors) {
      EXPECT_EQ(owner[s], -1) << family.name;
      owner[s] = 2;
    }
    for (int s = 0; s < count; ++s) {
      ASSERT_NE(owner[s], -1) << family.name << " supernode " << s;
      const BlockPattern::Supernode& node = pattern.supernodes[s];
      for (int u = node.updates_begin; u < node.updates_end; ++u) {
        const int source = owner[pattern.updates[u].source];
        EXPECT_TRUE(owner[s] == 2 || source == owner[s]) << family.name << ": a subtree set updated from elsewhere";
      }
    }
  }
}

}  // namespace
}  // namespace shape_manifold::test
