// The own sparse Cholesky (BlockCholesky) against CHOLMOD and Eigen's SimplicialLLT on the same
// matrices, printed as a Markdown table:
//
//   solver_comparison_benchmark [--refine N] FOLDER [[--refine N] FOLDER ...] [--simplicial-rows N]
//
// Each FOLDER holds the poses of one character (../shared/datasets/<set>); a --refine before it splits
// every triangle into four N times. Two matrices per set, both taken from the solvers that factor
// them in a reconstruction, with the features of the blend halfway between the first two poses:
// the frame solve's weighted connection Laplacian (3 x 3 blocks per triangle) and the accurate mode's
// Levenberg-Marquardt matrix H + lambda diag(H), H = J^T J plus the stretched edges' curvature (3 x 3
// blocks per vertex), at the fast mode's result, with the damping of the first iteration. Every
// solver analyses (orders and factors symbolically) once, factors three times (the best time is
// printed: the refactorisation that a reconstruction repeats) and solves the same 3-column right-hand
// side. "factor entries" counts the scalars each factor stores (supernodal panels count their whole
// diagonal blocks); the residual |A x - b| / |b| (Frobenius) is computed by one route for all, to
// show that they solve one system.
// CHOLMOD runs twice, supernodal and simplicial, both with its default ordering choice (AMD, METIS
// where AMD fills badly). Its threads are the environment's: its supernodal factorisation sizes its
// OpenMP regions by CHOLMOD_OMP_NUM_THREADS (4 in Debian's cholmod_core.h), not by OMP_NUM_THREADS, so
// only OMP_THREAD_LIMIT caps them; and its dense work runs in the BLAS that the process loaded (LD_LIBRARY_PATH picks another; OpenBLAS reads
// OPENBLAS_NUM_THREADS); the header prints all three. The simplicial factorisations (CHOLMOD's and
// Eigen's SimplicialLLT with AMD) run only on matrices of at most --simplicial-rows scalar rows
// (default 300000).

#include "benchmark_meshes.h"

#include "core/local_triangles.h"
#include "shape_manifold/mesh_reconstruction.h"
#include "shape_manifold/shell_energy.h"
#include "solvers/block_cholesky.h"
#include "core/reference_frames.h"
#include "solvers/frame_solver.h"
#include "solvers/shell_solver.h"

#include <Eigen/SparseCholesky>
#include <cholmod.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

using namespace shape_manifold;

namespace {

using Sparse = Eigen::SparseMatrix<double>;
using Rhs = detail::BlockCholesky::Rhs;

struct SetArgument {
  std::string folder;
  int refine = 0;
};

struct Arguments {
  std::vector<SetArgument> sets;
  Eigen::Index simplicial_rows = 300000;
};

Arguments parse(int argc, char** argv) {
  Arguments args;
  int refine = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--refine") {
      refine = static_cast<int>(benchmarks::flag_number(argc, argv, i));
    } else if (flag == "--simplicial-rows") {
      args.simplicial_rows = benchmarks::flag_number(argc, argv, i);
    } else {
      args.sets.push_back({flag, refine});
      refine = 0;
    }
  }
  if (args.sets.empty()) {
    throw std::invalid_argument("usage: solver_comparison_benchmark [--refine N] FOLDER [[--refine N] FOLDER ...] [--simplicial-rows N]");
  }
  return args;
}

double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// Runs `work` `repeats` times and returns the shortest time in milliseconds.
double best_of(int repeats, const std::function<void()>& work) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    work();
    best = std::min(best, milliseconds_since(start));
  }
  return best;
}

// The BLAS library mapped into this process (CHOLMOD's dense kernels), from /proc/self/maps.
std::string loaded_blas() {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto slash = line.find('/');
    if (slash != std::string::npos && line.find("blas", slash) != std::string::npos) return line.substr(slash);
  }
  return "none found";
}

// One solver's figures on one matrix.
struct Row {
  std::string solver;
  double analyse_ms = 0.0, factor_ms = 0.0, solve_ms = 0.0;
  double factor_entries = 0.0;
  double residual = 0.0;
};

double relative_residual(const Sparse& a, const Eigen::MatrixXd& x, const Rhs& b) {
  return (a * x - b).norm() / b.norm();
}

// The block graph of A (block rows coupled by a stored block), as BlockPattern takes it.
std::vector<std::vector<int>> block_graph(const Sparse& a) {
  std::vector<std::vector<int>> neighbours(a.rows() / 3);
  for (Eigen::Index c = 0; c < a.outerSize(); c += 3) {
    for (Sparse::InnerIterator it(a, c); it; ++it) {
      const int i = static_cast<int>(it.row() / 3), j = static_cast<int>(c / 3);
      if (i != j && (neighbours[j].empty() || neighbours[j].back() != i)) neighbours[j].push_back(i);
    }
  }
  return neighbours;
}

// The own solver on the values already in `own` (whose pattern the solver analysed at setup); the
// analysis is timed on a fresh pattern of the same block graph.
Row own_solver(detail::BlockCholesky& own, const Sparse& a, const Rhs& b, int threads) {
  Row row;
  row.solver = "own BlockCholesky, " + std::to_string(threads) + (threads == 1 ? " thread" : " threads");
  const std::vector<std::vector<int>> graph = block_graph(a);
  row.analyse_ms = best_of(1, [&] { detail::BlockPattern pattern(graph); });
  bool definite = true;
  row.factor_ms = best_of(3, [&] { definite = own.factorize(threads) && definite; });
  if (!definite) throw std::runtime_error(row.solver + ": matrix not positive definite");
  Rhs x;
  row.solve_ms = best_of(3, [&] { x = own.solve(b); });
  row.factor_entries = static_cast<double>(own.pattern().factor_size);
  row.residual = relative_residual(a, x, b);
  return row;
}

const char* ordering_name(int ordering) {
  switch (ordering) {
    case CHOLMOD_AMD: return "AMD";
    case CHOLMOD_METIS: return "METIS";
    case CHOLMOD_NESDIS: return "NESDIS";
    default: return "other";
  }
}

// supernodal: CHOLMOD_SUPERNODAL or CHOLMOD_SIMPLICIAL.
Row cholmod_solver(const Sparse& a, const Rhs& b, int supernodal) {
  cholmod_common common;
  cholmod_start(&common);
  common.supernodal = supernodal;
  // The lower triangle of A, by columns: CHOLMOD's symmetric storage (stype -1).
  const Sparse lower = a.triangularView<Eigen::Lower>();
  cholmod_sparse* matrix = cholmod_allocate_sparse(lower.rows(), lower.cols(), lower.nonZeros(), 1, 1, -1, CHOLMOD_REAL, &common);
  std::copy(lower.outerIndexPtr(), lower.outerIndexPtr() + lower.cols() + 1, static_cast<int*>(matrix->p));
  std::copy(lower.innerIndexPtr(), lower.innerIndexPtr() + lower.nonZeros(), static_cast<int*>(matrix->i));
  std::copy(lower.valuePtr(), lower.valuePtr() + lower.nonZeros(), static_cast<double*>(matrix->x));
  cholmod_dense* rhs = cholmod_allocate_dense(b.rows(), b.cols(), b.rows(), CHOLMOD_REAL, &common);
  Eigen::Map<Eigen::MatrixXd>(static_cast<double*>(rhs->x), b.rows(), b.cols()) = b;

  Row row;
  cholmod_factor* factor = nullptr;
  row.analyse_ms = best_of(1, [&] { factor = cholmod_analyze(matrix, &common); });
  row.factor_ms = best_of(3, [&] { cholmod_factorize(matrix, factor, &common); });
  row.solver = std::string("CHOLMOD ") + (factor->is_super ? "supernodal" : "simplicial") + " (" + ordering_name(common.method[common.selected].ordering) + ")";
  if (common.status != CHOLMOD_OK) throw std::runtime_error("CHOLMOD: factorisation failed, status " + std::to_string(common.status));
  cholmod_dense* solution = nullptr;
  row.solve_ms = best_of(3, [&] {
    cholmod_free_dense(&solution, &common);
    solution = cholmod_solve(CHOLMOD_A, factor, rhs, &common);
  });
  row.factor_entries = static_cast<double>(factor->is_super ? factor->xsize : factor->nzmax);
  row.residual = relative_residual(a, Eigen::Map<const Eigen::MatrixXd>(static_cast<double*>(solution->x), b.rows(), b.cols()), b);
  cholmod_free_dense(&solution, &common);
  cholmod_free_dense(&rhs, &common);
  cholmod_free_factor(&factor, &common);
  cholmod_free_sparse(&matrix, &common);
  cholmod_finish(&common);
  return row;
}

Row simplicial_solver(const Sparse& a, const Rhs& b) {
  Row row;
  row.solver = "Eigen SimplicialLLT (AMD)";
  Eigen::SimplicialLLT<Sparse, Eigen::Lower> llt;
  row.analyse_ms = best_of(1, [&] { llt.analyzePattern(a); });
  row.factor_ms = best_of(3, [&] { llt.factorize(a); });
  if (llt.info() != Eigen::Success) throw std::runtime_error("SimplicialLLT: factorisation failed");
  Eigen::MatrixXd x;
  row.solve_ms = best_of(3, [&] { x = llt.solve(Eigen::MatrixXd(b)); });
  row.factor_entries = static_cast<double>(llt.matrixL().nestedExpression().nonZeros());
  row.residual = relative_residual(a, x, b);
  return row;
}

// Every solver on A x = b, one table row each; `own` holds A's blocks in its solver's pattern.
void compare(const std::string& set, const std::string& matrix_name, detail::BlockCholesky& own, const Rhs& b,
             Eigen::Index simplicial_rows) {
  const Sparse a = own.matrix();
  std::vector<Row> rows;
  rows.push_back(own_solver(own, a, b, 1));
  rows.push_back(own_solver(own, a, b, 2));
  rows.push_back(cholmod_solver(a, b, CHOLMOD_SUPERNODAL));
  if (a.rows() <= simplicial_rows) {
    rows.push_back(cholmod_solver(a, b, CHOLMOD_SIMPLICIAL));
    rows.push_back(simplicial_solver(a, b));
  }
  for (const Row& row : rows) {
    std::printf("| %s | %s | %ld | %ld | %s | %.1f | %.1f | %.1f | %.3g | %.1e |\n", set.c_str(), matrix_name.c_str(),
                static_cast<long>(a.rows()), static_cast<long>(a.nonZeros()), row.solver.c_str(), row.analyse_ms,
                row.factor_ms, row.solve_ms, row.factor_entries, row.residual);
  }
  if (a.rows() > simplicial_rows) {
    std::printf("| %s | %s | %ld | %ld | simplicial factorisations not run (more than --simplicial-rows %ld rows) | | | | | |\n",
                set.c_str(), matrix_name.c_str(), static_cast<long>(a.rows()), static_cast<long>(a.nonZeros()),
                static_cast<long>(simplicial_rows));
  }
}

Eigen::Map<const Points> pose(const RowMatrix& poses, Eigen::Index j, int vertex_count) {
  return Eigen::Map<const Points>(poses.row(j).data(), vertex_count, 3);
}

void benchmark_set(const SetArgument& argument, Eigen::Index simplicial_rows) {
  std::string name = argument.folder;
  while (!name.empty() && name.back() == '/') name.pop_back();
  name = name.substr(name.find_last_of('/') + 1);
  benchmarks::PoseSet set = benchmarks::read_pose_set(name, argument.folder);
  for (int r = 0; r < argument.refine; ++r) set = benchmarks::refine_midpoints(set);
  if (argument.refine > 0) name += " refined x" + std::to_string(argument.refine);
  name += " (" + std::to_string(set.vertex_count()) + " V)";
  const int V = set.vertex_count();
  const MeshTopology topology = MeshTopology::from_polygons(V, set.corner_vertices, set.polygon_sizes);
  const int E = topology.edge_count();
  const RowMatrix keyframes = pose_features(topology, set.poses.topRows(2));
  const Eigen::VectorXd features = 0.5 * (keyframes.row(0) + keyframes.row(1)).transpose();
  const Points reference = 0.5 * (pose(set.poses, 0, V) + pose(set.poses, 1, V));
  const ReconstructionOptions options;

  const detail::FrameSolver frames(topology);
  const detail::LocalTriangles local = detail::build_local_triangles(topology, features.tail(E), options.min_relative_height);
  detail::FrameWorkspace workspace;
  const detail::ReferenceFrames placed =
      detail::reference_frames(topology, local, reference, features.tail(E), Eigen::VectorXd());
  const Rhs frame_rhs = frames.connection_system(local, features.head(E), placed.maps, placed.trust, workspace);
  compare(name, "frame solve", *workspace.connection, frame_rhs, simplicial_rows);

  // The accurate mode starts from the fast mode's result; its first damping is 1e-6.
  const Points start = Reconstructor(topology, options).reconstruct(features, reference, false).positions;
  const ShellEnergy energy(topology, features, options.bending_weight, options.area_weight, options.min_relative_height);
  detail::ShellSolver shell(topology);
  const Rhs shell_rhs = shell.normal_system(energy, start, 1e-6);
  compare(name, "shell solve", shell.normal(), shell_rhs, simplicial_rows);
}

}  // namespace

int main(int argc, char** argv) try {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // lines appear as measured, also when piped to a file
  const Arguments args = parse(argc, argv);
  auto environment = [](const char* name) {
    const char* value = std::getenv(name);
    return std::string(name) + "=" + (value ? value : "(unset)");
  };
  std::printf("BLAS for CHOLMOD: %s; %s, %s\n\n", loaded_blas().c_str(), environment("OMP_THREAD_LIMIT").c_str(),
              environment("OPENBLAS_NUM_THREADS").c_str());
  std::printf("| set | matrix | rows | nnz(A) | solver | analyse ms | factor ms (best of 3) | solve ms | factor entries | residual |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const SetArgument& set : args.sets) benchmark_set(set, args.simplicial_rows);
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "solver_comparison_benchmark: %s\n", error.what());
  return 1;
}
