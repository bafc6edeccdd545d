/// @file bind_mesh_reconstruction.cpp
/// Features -> mesh: ReconstructionMode, ReconstructionOptions, ReconstructionReport, Reconstructor,
/// reconstruct_mesh and reconstruct_sequence. Every solve runs with the GIL released.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/mesh_reconstruction.h"

#include <string>

namespace shape_manifold::bindings {
namespace {

/// "name=repr(value)" for the __repr__ of option and report structs.
template <typename Value>
std::string field(const char* name, const Value& value) {
  return std::string(name) + "=" + std::string(py::repr(py::cast(value)));
}

py::ssize_t feature_count(const MeshTopology& topology) { return 2 * static_cast<py::ssize_t>(topology.edge_count()); }

py::tuple positions_and_report(ReconstructionResult result) {
  const py::ssize_t rows = result.positions.rows();
  return py::make_tuple(owning_array(std::move(result.positions), {rows, 3}), result.report);
}

ReconstructionOptions make_options(ReconstructionMode mode, double bending_weight, double area_weight,
                                   double anchor_weight, double misfit_scale, int max_shell_iterations,
                                   double shell_tolerance, double min_relative_height,
                                   const std::optional<ArrayLike>& placement_weights, int threads) {
  ReconstructionOptions options;
  options.mode = mode;
  options.bending_weight = bending_weight;
  options.area_weight = area_weight;
  options.anchor_weight = anchor_weight;
  options.misfit_scale = misfit_scale;
  options.max_shell_iterations = max_shell_iterations;
  options.shell_tolerance = shell_tolerance;
  options.min_relative_height = min_relative_height;
  options.placement_weights = optional_weights(placement_weights, "placement_weights", {"#V", -1});
  options.threads = threads;
  return options;
}

std::string options_repr(const ReconstructionOptions& o) {
  return "ReconstructionOptions(mode=" + std::string(py::str(py::cast(o.mode))) + ", " + field("bending_weight", o.bending_weight) + ", " +
         field("area_weight", o.area_weight) + ", " + field("anchor_weight", o.anchor_weight) + ", " +
         field("misfit_scale", o.misfit_scale) + ", " +
         field("max_shell_iterations", o.max_shell_iterations) + ", " +
         field("shell_tolerance", o.shell_tolerance) + ", " + field("min_relative_height", o.min_relative_height) +
         ", placement_weights=<" + std::to_string(o.placement_weights.size()) + " values>, " +
         field("threads", o.threads) + ")";
}

std::string report_repr(const ReconstructionReport& r) {
  return "ReconstructionReport(" + field("energy", r.energy) + ", " +
         field("max_relative_length_error", r.max_relative_length_error) + ", " +
         field("shell_iterations", r.shell_iterations) + ", " +
         field("repaired_triangles", r.repaired_triangles) + ", " + field("warm_started", r.warm_started) + ", " +
         field("converged", r.converged) + ")";
}

py::tuple reconstruct_frame(Reconstructor& reconstructor, const ArrayLike& features, const ArrayLike& reference,
                            bool warm_start, const Cancellation* cancellation) {
  const MeshTopology& topology = reconstructor.topology();
  const auto target = vector_view(features, "features", {"2#E", feature_count(topology)});
  const auto placement = points_view(reference, "reference", {"#V", topology.vertex_count()});
  ReconstructionResult result;
  {
    py::gil_scoped_release release;
    result = reconstructor.reconstruct(target.map, placement.map, warm_start, cancellation);
  }
  return positions_and_report(std::move(result));
}

py::tuple reconstruct_once(const MeshTopology& topology, const ArrayLike& features, const ArrayLike& reference,
                           const ReconstructionOptions& options) {
  const auto target = vector_view(features, "features", {"2#E", feature_count(topology)});
  const auto placement = points_view(reference, "reference", {"#V", topology.vertex_count()});
  ReconstructionResult result;
  {
    py::gil_scoped_release release;
    result = reconstruct_mesh(topology, target.map, placement.map, options);
  }
  return positions_and_report(std::move(result));
}

py::tuple reconstruct_frames(const Reconstructor& prototype, const ArrayLike& features, const ArrayLike& references,
                             int threads, const Cancellation* cancellation) {
  if (threads < 0) throw py::value_error("threads must be >= 0 (0: all hardware threads), got " + std::to_string(threads));
  const MeshTopology& topology = prototype.topology();
  const auto targets = stack_view(features, "features", {{"m", -1}, {"2#E", feature_count(topology)}});
  const py::ssize_t frames = targets.map.rows();
  const auto placements =
      stack_view(references, "references", {{"m", frames}, {"#V", topology.vertex_count()}, {"3", 3}});
  SequenceResult result;
  {
    py::gil_scoped_release release;
    result = reconstruct_sequence(prototype, targets.map, placements.map, threads, cancellation);
  }
  py::array positions = owning_array(std::move(result.positions), {frames, topology.vertex_count(), 3});
  return py::make_tuple(std::move(positions), py::cast(std::move(result.reports)));
}

void bind_mode(py::module_& module) {
  py::enum_<ReconstructionMode>(module, "ReconstructionMode", "Which solver a reconstruction runs.")
      .value("Fast", ReconstructionMode::Fast, "frames and Poisson solves only: for live preview")
      .value("Accurate", ReconstructionMode::Accurate,
             "then Levenberg-Marquardt on the shell energy to convergence: for baking");
}

void bind_options(py::module_& module) {
  const ReconstructionOptions defaults;
  py::class_<ReconstructionOptions>(module, "ReconstructionOptions", "Settings of a reconstruction.")
      .def(py::init(&make_options), py::kw_only(), py::arg("mode") = defaults.mode,
           py::arg("bending_weight") = defaults.bending_weight, py::arg("area_weight") = defaults.area_weight,
           py::arg("anchor_weight") = defaults.anchor_weight, py::arg("misfit_scale") = defaults.misfit_scale,
           py::arg("max_shell_iterations") = defaults.max_shell_iterations,
           py::arg("shell_tolerance") = defaults.shell_tolerance,
           py::arg("min_relative_height") = defaults.min_relative_height, py::arg("placement_weights") = py::none(),
           py::arg("threads") = defaults.threads,
           "Options from keywords; every field defaults to the core's default.")
      .def_readwrite("mode", &ReconstructionOptions::mode, "ReconstructionMode: Fast (preview) or Accurate (baking)")
      .def_readwrite("bending_weight", &ReconstructionOptions::bending_weight,
                     "weight mu of bending against stretching in the shell energy")
      .def_readwrite("area_weight", &ReconstructionOptions::area_weight,
                     "weight kappa of the triangle-area term in the shell energy, which keeps accurate mode from "
                     "pressing thin triangles flat; 0 leaves lengths and angles alone")
      .def_readwrite("anchor_weight", &ReconstructionOptions::anchor_weight,
                     "weight rho of accurate mode's pull towards the frame's fast result (per vertex, in units of "
                     "its mean edge length), which keeps a sequence of frames from jumping between far-apart "
                     "minima of the shell energy; 0: the shell energy alone")
      .def_readwrite("misfit_scale", &ReconstructionOptions::misfit_scale,
                     "misfit (a fraction of a triangle's size) at which the position solve takes a triangle that "
                     "cannot be fitted among its neighbours halfway towards the reference's, where the reference "
                     "is trusted; 0 keeps every triangle's own shape")
      .def_readwrite("max_shell_iterations", &ReconstructionOptions::max_shell_iterations,
                     "most Levenberg-Marquardt iterations in accurate mode")
      .def_readwrite("shell_tolerance", &ReconstructionOptions::shell_tolerance,
                     "accurate mode has converged when the model of its next step promises to lower "
                     "the energy by less than this fraction of it (a gradient test)")
      .def_readwrite("min_relative_height", &ReconstructionOptions::min_relative_height,
                     "thinnest triangle allowed (height over longest side), in (0, 0.5)")
      .def_readwrite("threads", &ReconstructionOptions::threads,
                     "threads of one frame's factorisations: 1, 2, or 0 for 2 on a machine with two or more")
      .def_property(
          "placement_weights",
          [](const ReconstructionOptions& o) {
            return owning_array(Eigen::VectorXd(o.placement_weights), {o.placement_weights.size()});
          },
          [](ReconstructionOptions& o, const std::optional<ArrayLike>& weights) {
            o.placement_weights = optional_weights(weights, "placement_weights", {"#V", -1});
          },
          "(#V,) non-negative weights of the rigid fit onto the reference; empty (set None) for all 1. "
          "Reading returns a copy.")
      .def("__repr__", &options_repr);
}

void bind_report(py::module_& module) {
  py::class_<ReconstructionReport>(module, "ReconstructionReport",
                                   "What a reconstruction did and how well its result fits the features.")
      .def_readonly("energy", &ReconstructionReport::energy, "shell energy of the result against the features")
      .def_readonly("max_relative_length_error", &ReconstructionReport::max_relative_length_error,
                    "max over edges of |l - L| / L")
      .def_readonly("shell_iterations", &ReconstructionReport::shell_iterations,
                    "Levenberg-Marquardt iterations (accurate mode)")
      .def_readonly("repaired_triangles", &ReconstructionReport::repaired_triangles,
                    "triangles whose target lengths had to be repaired")
      .def_readonly("warm_started", &ReconstructionReport::warm_started,
                    "accurate mode: started from the previous frame's result")
      .def_readonly("converged", &ReconstructionReport::converged, "accurate mode: the energy met its tolerance")
      .def("__repr__", &report_repr);
}

void bind_reconstructor(py::module_& module) {
  py::class_<Reconstructor>(module, "Reconstructor",
                            "Stateful reconstruction for one connectivity: factors what depends on connectivity once "
                            "and keeps the last result, from which accurate mode starts the next frame when that is closer than the fast result. Calls from several threads "
                            "at once run one after another; for parallel frames use reconstruct_sequence().")
      .def(py::init<const MeshTopology&, ReconstructionOptions>(), py::arg("topology"),
           py::arg("options") = ReconstructionOptions(),
           "Raises ValueError naming the field if options.placement_weights has the wrong size or a negative "
           "entry, options.min_relative_height is outside (0, 0.5), max_shell_iterations is negative, "
           "shell_tolerance, bending_weight, area_weight, anchor_weight or misfit_scale is negative or not finite, or threads is not 0, 1 or 2.")
      .def("reconstruct", &reconstruct_frame, py::arg("features"), py::arg("reference"), py::arg("warm_start") = true,
           py::arg("cancellation") = nullptr,
           "Reconstructs one frame from a (2#E,) feature vector (e.g. a blend sum_j c_j F_j), placed per piece on "
           "the (#V, 3) reference (normally the vertex blend sum_j c_j X_j), which loose vertices copy. warm_start: "
           "accurate mode starts from the previous result when its energy is lower than the fast result's. Returns "
           "(positions (#V, 3) float64, ReconstructionReport). Raises ValueError on wrong sizes, a NaN or infinite "
           "value or a negative target length. Releases the GIL; a Cancellation requested meanwhile stops accurate "
           "mode within an iteration, raising Cancelled.")
      .def("reset_warm_start", &Reconstructor::reset_warm_start, "Forgets the previous solution: the next frame starts cold.")
      .def_property_readonly(
          "options", [](const Reconstructor& r) { return r.options(); }, "ReconstructionOptions in force (a copy)")
      .def_property_readonly("topology", &Reconstructor::topology,
                             "MeshTopology it was built for (a view that keeps the reconstructor alive)");
}

}  // namespace

void bind_mesh_reconstruction(py::module_& module) {
  bind_mode(module);
  bind_options(module);
  bind_report(module);
  bind_reconstructor(module);
  module.def("reconstruct_mesh", &reconstruct_once, py::arg("topology"), py::arg("features"), py::arg("reference"),
             py::arg("options") = ReconstructionOptions(),
             "One-shot, cold reconstruction of one frame: see Reconstructor.reconstruct(). Returns "
             "(positions (#V, 3) float64, ReconstructionReport).");
  module.def("reconstruct_sequence", &reconstruct_frames, py::arg("reconstructor"), py::arg("features"),
             py::arg("references"), py::arg("threads") = 0, py::arg("cancellation") = nullptr,
             "Reconstructs m frames, features (m, 2#E) and references (m, #V, 3), on `threads` threads (0: all "
             "hardware threads), each warm-starting along its own contiguous run of frames with a copy of "
             "`reconstructor` (whose own warm state is not used or changed). Returns (positions (m, #V, 3) "
             "float64, list of m ReconstructionReport). Releases the GIL; a Cancellation requested meanwhile stops "
             "every thread within a frame or an accurate iteration, raising Cancelled.");
}

}  // namespace shape_manifold::bindings
