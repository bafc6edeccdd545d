#include "solvers/fill_reducing_order.h"

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <metis.h>

#include <algorithm>
#include <csignal>
#include <mutex>
#include <numeric>
#include <stdexcept>

namespace shape_manifold::detail {

std::vector<int> minimum_degree_order(const std::vector<std::vector<int>>& neighbours) {
  const int n = static_cast<int>(neighbours.size());
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i) {
    entries.emplace_back(i, i, 1.0);
    for (int j : neighbours[i]) entries.emplace_back(i, j, 1.0);
  }
  Eigen::SparseMatrix<double> pattern(n, n);
  pattern.setFromTriplets(entries.begin(), entries.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> permutation;
  Eigen::AMDOrdering<int>()(pattern, permutation);
  return std::vector<int>(permutation.indices().data(), permutation.indices().data() + n);
}

namespace {

// The process's handlers of the signals GKlib traps (SIGTERM, its SIGERR, and SIGABRT, its SIGMEM), as
// they were before METIS_NodeND and put back, flags and all, after it: GKlib puts them back with signal(),
// which leaves a handler that runs once (SA_RESETHAND), so that the caller's second SIGTERM (a farm's
// timeout, Ctrl+C's clean-up interrupted) would kill the process outright.
class KeptSignalHandlers {
 public:
#if defined(__unix__) || defined(__APPLE__)
  KeptSignalHandlers() {
    sigaction(SIGTERM, nullptr, &terminate_);
    sigaction(SIGABRT, nullptr, &abort_);
  }
  ~KeptSignalHandlers() {
    sigaction(SIGTERM, &terminate_, nullptr);
    sigaction(SIGABRT, &abort_, nullptr);
  }
  KeptSignalHandlers(const KeptSignalHandlers&) = delete;
  KeptSignalHandlers& operator=(const KeptSignalHandlers&) = delete;

 private:
  struct sigaction terminate_ {}, abort_ {};
#endif
};

}  // namespace

std::vector<int> nested_dissection_order(const std::vector<std::vector<int>>& neighbours) {
  const idx_t n = static_cast<idx_t>(neighbours.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n < 2) return order;
  // METIS wants a simple graph in CSR form: no loops, no repeated edges.
  std::vector<idx_t> offsets{0}, adjacent, list;
  for (idx_t i = 0; i < n; ++i) {
    list.assign(neighbours[i].begin(), neighbours[i].end());
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    list.erase(std::remove(list.begin(), list.end(), i), list.end());
    adjacent.insert(adjacent.end(), list.begin(), list.end());
    offsets.push_back(static_cast<idx_t>(adjacent.size()));
  }
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_NUMBERING] = 0;
  std::vector<idx_t> permutation(n), inverse(n);
  idx_t count = n;
  // METIS_NodeND is not re-entrant in its results, so calls take turns. Debian's METIS 5.1 builds GKlib
  // without its own generator (no USE_GKRAND): gk_randinit and gk_randint32/64 are libc's srand and
  // rand (see `objdump -d libmetis.so.5`), and every call reseeds that one process-wide generator
  // (InitRandom, seed 4321) and then draws from it. GKlib's memory core (gkmcore) is thread-local, and
  // glibc's rand takes a lock, so concurrent calls do not corrupt memory; but they interleave their
  // draws, so that their orders, and through them the rounding of the results, would depend on timing
  // (the test NestedDissectionIsTheSameFromConcurrentThreads catches it). The concurrent callers are
  // the solvers that reconstruct_sequence's workers build. A caller elsewhere in the process that uses
  // rand() during a call still perturbs the order; no lock here can prevent that.
  static std::mutex metis;
  const std::lock_guard<std::mutex> turn(metis);
  const KeptSignalHandlers kept;
  if (METIS_NodeND(&count, offsets.data(), adjacent.data(), nullptr, options, permutation.data(), inverse.data()) != METIS_OK) {
    throw std::runtime_error("nested dissection: METIS_NodeND failed");
  }
  // permutation[k] is the vertex eliminated k-th (row k of the permuted matrix is its row).
  std::copy(permutation.begin(), permutation.end(), order.begin());
  return order;
}

}  // namespace shape_manifold::detail
