#include "solvers/fill_reducing_order.h"

#include "block_graphs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <numeric>
#include <thread>

namespace shape_manifold::test {
namespace {

TEST(FillReducingOrder, OrdersEveryVertexOnceAndTheSameWayEachTime) {
  for (const NamedGraph& family : block_graph_families()) {
    for (auto method : {detail::minimum_degree_order, detail::nested_dissection_order}) {
      std::vector<int> order = method(family.graph);
      EXPECT_EQ(order, method(family.graph)) << family.name;
      std::sort(order.begin(), order.end());
      std::vector<int> identity(family.graph.size());
      std::iota(identity.begin(), identity.end(), 0);
      EXPECT_EQ(order, identity) << family.name;
    }
  }
}

// METIS draws from libc's process-wide random generator: calls from two threads at once must still
// give the serial order. The graph is large enough that concurrent calls overlap for long and draw
// many numbers (calls on a graph of tens of vertices rarely overlap: they would not show a missing lock).
TEST(FillReducingOrder, NestedDissectionIsTheSameFromConcurrentThreads) {
  const Graph graph = triangle_dual(30, 30);
  const std::vector<int> serial = detail::nested_dissection_order(graph);
  std::vector<std::vector<int>> orders(2 * 20);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (int k = t; k < static_cast<int>(orders.size()); k += 2) orders[k] = detail::nested_dissection_order(graph);
    });
  }
  for (auto& thread : threads) thread.join();
  for (const auto& order : orders) EXPECT_EQ(order, serial);
}

#if defined(__unix__) || defined(__APPLE__)
void count_signal(int) {}

// METIS (GKlib) traps SIGTERM while it runs and puts the handler back as one that runs once: a caller's
// handler must stay as it was installed, so that a second SIGTERM is handled too.
TEST(FillReducingOrder, NestedDissectionLeavesTheCallersSignalHandlersAsTheyWere) {
  struct sigaction mine {}, before {}, after {};
  mine.sa_handler = count_signal;
  sigemptyset(&mine.sa_mask);
  mine.sa_flags = SA_RESTART;
  ASSERT_EQ(sigaction(SIGTERM, &mine, &before), 0);
  detail::nested_dissection_order(triangle_dual(10, 10));
  sigaction(SIGTERM, &before, &after);
  EXPECT_EQ(after.sa_handler, count_signal);
  EXPECT_EQ(after.sa_flags & (SA_RESETHAND | SA_NODEFER), 0);
}
#endif

// A chain split in the middle: its last vertex eliminated is an inner one, not an end (natural order).
TEST(FillReducingOrder, NestedDissectionEliminatesASeparatorLast) {
  Graph chain(31);
  for (int i = 0; i + 1 < 31; ++i) {
    chain[i].push_back(i + 1);
    chain[i + 1].push_back(i);
  }
  const int last = detail::nested_dissection_order(chain).back();
  EXPECT_GT(last, 4);
  EXPECT_LT(last, 26);
}

}  // namespace
}  // namespace shape_manifold::test
