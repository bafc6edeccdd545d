#include "shape_manifold/mesh_reconstruction.h"

#include "solvers/frame_solver.h"
#include "solvers/position_solver.h"
#include "core/local_triangles.h"
#include "core/reference_frames.h"
#include "shape_manifold/rigid_alignment.h"
#include "shape_manifold/shell_energy.h"
#include "solvers/shell_solver.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

namespace shape_manifold {
namespace detail {

// What depends on connectivity only, shared by every copy of a Reconstructor.
struct ReconstructionSystem {
  explicit ReconstructionSystem(const MeshTopology& mesh) : topology(mesh), frames(topology), positions(topology) {}

  MeshTopology topology;
  FrameSolver frames;
  PositionSolver positions;
};

// Per-copy state: the previous solution (warm start) and the accurate mode's solver, and the lock that
// lets one reconstructor serve several threads, one call at a time.
struct ReconstructionWorkspace {
  std::mutex busy;
  Frames frames;
  FrameWorkspace frame_workspace;
  bool has_previous = false;
  Points previous;  // last result, before placement
  std::unique_ptr<ShellSolver> shell;
};

namespace {

// Turns each dual component (triangles joined through interior edges) to best match the reference's
// triangle orientations. Pieces made of several such components (joined only at non-manifold edges or
// vertices) get their relative orientation from the reference, which the features do not fix.
void orient_components(const ReconstructionSystem& system, const LocalTriangles& local,
                       const Eigen::Ref<const Points>& reference, Frames& frames) {
  const MeshTopology& topology = system.topology;
  const auto& triangles = topology.triangles();
  std::vector<Eigen::Matrix3d> sums(system.frames.component_count(), Eigen::Matrix3d::Zero());
  for (int t = 0; t < topology.triangle_count(); ++t) {
    // Map local corners to the reference's corners: sum of outer products of centred corner pairs.
    Eigen::Matrix3d local_corners, reference_corners;
    for (int k = 0; k < 3; ++k) {
      local_corners.col(k) = frames[t] * Eigen::Vector3d(local.corners(t, 2 * k), local.corners(t, 2 * k + 1), 0.0);
      reference_corners.col(k) = reference.row(triangles(t, k)).transpose();
    }
    const Eigen::Matrix3d centred_local = local_corners.colwise() - local_corners.rowwise().mean();
    const Eigen::Matrix3d centred_reference = reference_corners.colwise() - reference_corners.rowwise().mean();
    sums[system.frames.triangle_component()[t]] += centred_reference * centred_local.transpose();
  }
  std::vector<Eigen::Matrix3d> turns(sums.size());
  for (std::size_t c = 0; c < sums.size(); ++c) turns[c] = nearest_rotation(sums[c]);
  for (int t = 0; t < topology.triangle_count(); ++t) frames[t] = turns[system.frames.triangle_component()[t]] * frames[t];
}

void check_frame_input(const MeshTopology& topology, const Eigen::Ref<const Eigen::VectorXd>& features,
                       const Eigen::Ref<const Points>& reference) {
  check_target_features(features, topology.edge_count());
  if (reference.rows() != topology.vertex_count()) {
    throw std::invalid_argument("reference has " + std::to_string(reference.rows()) + " rows; the mesh has " +
                                std::to_string(topology.vertex_count()) + " vertices");
  }
  require_computable(reference, "reference");
}

void require_finite_non_negative(double value, const char* name) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    std::ostringstream message;
    message << name << " must be finite and >= 0, got " << value;
    throw std::invalid_argument(message.str());
  }
}

}  // namespace
}  // namespace detail

Reconstructor::Reconstructor(const MeshTopology& topology, ReconstructionOptions options)
    : system_(std::make_shared<const detail::ReconstructionSystem>(topology)),
      workspace_(std::make_unique<detail::ReconstructionWorkspace>()),
      options_(std::move(options)) {
  check_options();
}

void Reconstructor::check_options() const {
  const auto& w = options_.placement_weights;
  const int V = system_->topology.vertex_count();
  if (w.size() != 0 && (w.size() != V || !w.allFinite() || (w.array() < 0.0).any())) {
    throw std::invalid_argument("placement weights must be " + std::to_string(V) + " finite non-negative values");
  }
  if (!(options_.min_relative_height > 0.0 && options_.min_relative_height < 0.5)) {
    throw std::invalid_argument("ReconstructionOptions.min_relative_height must lie in (0, 0.5)");
  }
  if (options_.max_shell_iterations < 0) {
    throw std::invalid_argument("ReconstructionOptions.max_shell_iterations must be >= 0, got " +
                                std::to_string(options_.max_shell_iterations));
  }
  detail::require_finite_non_negative(options_.shell_tolerance, "ReconstructionOptions.shell_tolerance");
  detail::require_finite_non_negative(options_.bending_weight, "ReconstructionOptions.bending_weight");
  detail::require_finite_non_negative(options_.area_weight, "ReconstructionOptions.area_weight");
  detail::require_finite_non_negative(options_.anchor_weight, "ReconstructionOptions.anchor_weight");
  detail::require_finite_non_negative(options_.misfit_scale, "ReconstructionOptions.misfit_scale");
  if (options_.threads < 0 || options_.threads > 2) {
    throw std::invalid_argument("ReconstructionOptions.threads must be 0, 1 or 2, got " +
                                std::to_string(options_.threads));
  }
}

Reconstructor Reconstructor::with_options(ReconstructionOptions options) const {
  Reconstructor copy(*this);
  copy.options_ = std::move(options);
  copy.check_options();
  return copy;
}

Reconstructor::Reconstructor(const Reconstructor& other)
    : system_(other.system_), workspace_(std::make_unique<detail::ReconstructionWorkspace>()), options_(other.options_) {}

Reconstructor& Reconstructor::operator=(const Reconstructor& other) {
  if (this != &other) {
    system_ = other.system_;
    workspace_ = std::make_unique<detail::ReconstructionWorkspace>();
    options_ = other.options_;
  }
  return *this;
}

Reconstructor::Reconstructor(Reconstructor&&) noexcept = default;
Reconstructor& Reconstructor::operator=(Reconstructor&&) noexcept = default;
Reconstructor::~Reconstructor() = default;

const MeshTopology& Reconstructor::topology() const { return system_->topology; }

void Reconstructor::reset_warm_start() {
  const std::lock_guard<std::mutex> lock(workspace_->busy);
  workspace_->has_previous = false;
}

ReconstructionResult Reconstructor::reconstruct(const Eigen::Ref<const Eigen::VectorXd>& features,
                                                const Eigen::Ref<const Points>& reference, bool warm_start,
                                                const Cancellation* cancellation) {
  const detail::ReconstructionSystem& system = *system_;
  const MeshTopology& topology = system.topology;
  detail::check_frame_input(topology, features, reference);
  check_cancellation(cancellation);
  const std::lock_guard<std::mutex> lock(workspace_->busy);  // the workspace below serves one call at a time
  const int E = topology.edge_count();
  ReconstructionResult result;
  ReconstructionReport& report = result.report;

  const detail::LocalTriangles local = detail::build_local_triangles(topology, features.tail(E), options_.min_relative_height);
  report.repaired_triangles = local.repaired_count;
  detail::Frames& frames = workspace_->frames;
  const int threads = options_.threads > 0 ? options_.threads : std::thread::hardware_concurrency() >= 2 ? 2 : 1;
  const detail::ReferenceFrames placed =
      detail::reference_frames(topology, local, reference, features.tail(E), options_.placement_weights);
  system.frames.solve(local, features.head(E), placed.maps, placed.trust, frames, workspace_->frame_workspace, threads);
  detail::orient_components(system, local, reference, frames);
  result.positions = system.positions.solve(local, frames, reference, placed.trust, options_.misfit_scale);

  const ShellEnergy energy(topology, features, options_.bending_weight, options_.area_weight,
                           options_.min_relative_height);
  if (options_.mode == ReconstructionMode::Accurate) {
    ShellEnergy objective = energy;
    objective.anchor(result.positions, options_.anchor_weight);  // this frame's fast result
    if (warm_start && workspace_->has_previous && objective.value(workspace_->previous) < objective.value(result.positions)) {
      result.positions = workspace_->previous;
      report.warm_started = true;
    }
    if (!workspace_->shell) workspace_->shell = std::make_unique<detail::ShellSolver>(topology);
    const detail::ShellSolveReport shell = workspace_->shell->minimize(
        objective, result.positions, options_.max_shell_iterations, options_.shell_tolerance, threads, cancellation);
    report.shell_iterations = shell.iterations;
    report.converged = shell.converged;
  }
  workspace_->previous = result.positions;
  workspace_->has_previous = true;
  align_pieces(topology, result.positions, reference, options_.placement_weights);
  if (!result.positions.allFinite()) throw std::runtime_error("reconstruction produced non-finite positions");
  report.energy = energy.value(result.positions);
  report.max_relative_length_error = energy.max_relative_length_error(result.positions);
  return result;
}

ReconstructionResult reconstruct_mesh(const MeshTopology& topology, const Eigen::Ref<const Eigen::VectorXd>& features,
                                      const Eigen::Ref<const Points>& reference, const ReconstructionOptions& options) {
  return Reconstructor(topology, options).reconstruct(features, reference, false);
}

SequenceResult reconstruct_sequence(const Reconstructor& prototype, const Eigen::Ref<const RowMatrix>& features,
                                    const Eigen::Ref<const RowMatrix>& references, int threads,
                                    const Cancellation* cancellation) {
  const MeshTopology& topology = prototype.topology();
  const Eigen::Index frames = features.rows();
  if (references.rows() != frames) {
    throw std::invalid_argument("reconstruct_sequence: " + std::to_string(frames) + " feature rows but " +
                                std::to_string(references.rows()) + " reference rows");
  }
  if (features.cols() != 2 * topology.edge_count() || references.cols() != 3 * topology.vertex_count()) {
    throw std::invalid_argument("reconstruct_sequence: rows must hold 2 x #E features and 3 x #V coordinates");
  }
  SequenceResult result;
  result.positions.resize(frames, references.cols());
  result.reports.resize(frames);
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = static_cast<int>(std::clamp<Eigen::Index>(threads > 0 ? threads : hardware, 1, std::max<Eigen::Index>(frames, 1)));
  std::vector<std::exception_ptr> errors(workers);
  ReconstructionOptions worker_options = prototype.options();
  if (workers > 1) worker_options.threads = 1;  // the workers already keep the cores busy
  auto run = [&](int worker) {
    try {
      Reconstructor reconstructor = prototype.with_options(worker_options);  // shares the factorisations, own warm state
      const Eigen::Index begin = frames * worker / workers, end = frames * (worker + 1) / workers;
      for (Eigen::Index f = begin; f < end; ++f) {
        const Eigen::VectorXd row = features.row(f).transpose();
        Eigen::Map<const Points> reference(references.row(f).data(), topology.vertex_count(), 3);
        ReconstructionResult frame = reconstructor.reconstruct(row, reference, true, cancellation);
        result.positions.row(f) = Eigen::Map<const Eigen::RowVectorXd>(frame.positions.data(), frame.positions.size());
        result.reports[f] = frame.report;
      }
    } catch (...) {
      errors[worker] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(run, w);
  run(0);
  for (auto& thread : pool) thread.join();
  for (const auto& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  return result;
}

}  // namespace shape_manifold
