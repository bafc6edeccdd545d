/// @file bind_shape_manifold.cpp
/// ShapeManifoldOptions and ShapeManifold: keyframes in, weights, shapes and frames out.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/shape_manifold.h"

#include <string>
#include <vector>

namespace shape_manifold::bindings {
namespace {

Eigen::Vector2d domain_point(const ArrayLike& point) { return vector_view(point, "point", {"2", 2}).map; }

Points2 points2(const std::optional<ArrayLike>& input, const char* name) {
  if (!input) return Points2(0, 2);
  require_shape(*input, name, {{"n", -1}, {"2", 2}});
  const Float64Array data = float64_array(*input, name);
  return Eigen::Map<const Points2>(data.data(), data.shape(0), 2);
}

py::array row_matrix(const RowMatrix& m) { return owning_array(RowMatrix(m), {m.rows(), m.cols()}); }

std::unique_ptr<ShapeManifold> make_manifold(const MeshTopology& topology, const ArrayLike& keyframes,
                                             const ShapeManifoldOptions& options,
                                             const std::optional<ArrayLike>& keyframe_points) {
  const auto poses = stack_view(keyframes, "keyframes", {{"n", -1}, {"#V", topology.vertex_count()}, {"3", 3}});
  const Points2 points = points2(keyframe_points, "keyframe_points");
  py::gil_scoped_release release;
  return std::make_unique<ShapeManifold>(topology, poses.map, options, points);
}

py::tuple preview(ShapeManifold& manifold, const ArrayLike& point) {
  const Eigen::Vector2d at = domain_point(point);
  ReconstructionResult result;
  {
    py::gil_scoped_release release;
    result = manifold.preview(at);
  }
  const py::ssize_t rows = result.positions.rows();
  return py::make_tuple(owning_array(std::move(result.positions), {rows, 3}), result.report);
}

py::tuple sample(const ShapeManifold& manifold, const ArrayLike& points, int threads, const Cancellation* cancellation) {
  if (threads < 0) throw py::value_error("threads must be >= 0 (0: all hardware threads), got " + std::to_string(threads));
  require_shape(points, "points", {{"m", -1}, {"2", 2}});
  const Points2 samples = points2(points, "points");
  SequenceResult result;
  {
    py::gil_scoped_release release;
    result = manifold.sample(samples, threads, cancellation);
  }
  const py::ssize_t frames = samples.rows();
  py::array positions = owning_array(std::move(result.positions), {frames, manifold.topology().vertex_count(), 3});
  return py::make_tuple(std::move(positions), py::cast(std::move(result.reports)));
}

py::tuple sample_weights(const ShapeManifold& manifold, const ArrayLike& weights, int threads,
                         const Cancellation* cancellation) {
  if (threads < 0) throw py::value_error("threads must be >= 0 (0: all hardware threads), got " + std::to_string(threads));
  const auto rows = stack_view(weights, "weights", {{"m", -1}, {"n", manifold.keyframe_count()}});
  SequenceResult result;
  {
    py::gil_scoped_release release;
    result = manifold.sample_weights(rows.map, threads, cancellation);
  }
  const py::ssize_t frames = rows.map.rows();
  py::array positions = owning_array(std::move(result.positions), {frames, manifold.topology().vertex_count(), 3});
  return py::make_tuple(std::move(positions), py::cast(std::move(result.reports)));
}

py::tuple preview_weights(ShapeManifold& manifold, const ArrayLike& weights) {
  const Eigen::VectorXd c = vector_view(weights, "weights", {"n", manifold.keyframe_count()}).map;
  ReconstructionResult result;
  {
    py::gil_scoped_release release;
    result = manifold.preview_weights(c);
  }
  const py::ssize_t rows = result.positions.rows();
  return py::make_tuple(owning_array(std::move(result.positions), {rows, 3}), result.report);
}

py::tuple sample_sequence(const ShapeManifold& manifold, const KeyframeSequence& sequence, const ArrayLike& parameters,
                          int threads, const Cancellation* cancellation) {
  if (threads < 0) throw py::value_error("threads must be >= 0 (0: all hardware threads), got " + std::to_string(threads));
  const std::vector<double> at = parameters_from(parameters);
  SequenceResult result;
  {
    py::gil_scoped_release release;
    result = manifold.sample_sequence(sequence, at, threads, cancellation);
  }
  const auto frames = static_cast<py::ssize_t>(at.size());
  py::array positions = owning_array(std::move(result.positions), {frames, manifold.topology().vertex_count(), 3});
  return py::make_tuple(std::move(positions), py::cast(std::move(result.reports)));
}

py::tuple preview_sequence(ShapeManifold& manifold, const KeyframeSequence& sequence, double parameter) {
  ReconstructionResult result;
  {
    py::gil_scoped_release release;
    result = manifold.preview_sequence(sequence, parameter);
  }
  const py::ssize_t rows = result.positions.rows();
  return py::make_tuple(owning_array(std::move(result.positions), {rows, 3}), result.report);
}

void bind_options(py::module_& module) {
  py::class_<ShapeManifoldOptions>(module, "ShapeManifoldOptions", "Settings of a shape manifold.")
      .def(py::init([](const LayoutOptions& layout, bool relax_layout, const LoopSurfaceOptions& surface,
                       const ReconstructionOptions& reconstruction, int domain_tessellation, bool hold_still_vertices,
                       bool carry_small_pieces) {
             if (domain_tessellation < 1) throw py::value_error("domain_tessellation must be >= 1");
             return ShapeManifoldOptions{layout, relax_layout, surface, reconstruction, domain_tessellation,
                                         hold_still_vertices, carry_small_pieces};
           }),
           py::kw_only(), py::arg("layout") = LayoutOptions(),
           py::arg("relax_layout") = ShapeManifoldOptions().relax_layout, py::arg("surface") = LoopSurfaceOptions(),
           py::arg("reconstruction") = ReconstructionOptions(),
           py::arg("domain_tessellation") = ShapeManifoldOptions().domain_tessellation,
           py::arg("hold_still_vertices") = ShapeManifoldOptions().hold_still_vertices,
           py::arg("carry_small_pieces") = ShapeManifoldOptions().carry_small_pieces)
      .def_readwrite("layout", &ShapeManifoldOptions::layout, "LayoutOptions: keyframe layout (LLE by default)")
      .def_readwrite("relax_layout", &ShapeManifoldOptions::relax_layout,
                     "where the domain over a computed layout folds, move its points towards relax_layout()'s drawing by "
                     "the least of 1/4, 1/2, 3/4 or all of the way that unfolds it; False keeps the raw layout always; "
                     "given keyframe_points are used as given")
      .def_readwrite("surface", &ShapeManifoldOptions::surface, "LoopSurfaceOptions: exact or progressive interpolation")
      .def_readwrite("reconstruction", &ShapeManifoldOptions::reconstruction,
                     "ReconstructionOptions of sample(); preview() always runs fast mode")
      .def_readwrite("domain_tessellation", &ShapeManifoldOptions::domain_tessellation,
                     "tessellation rate of each control face, for point location and drawing")
      .def_readwrite("hold_still_vertices", &ShapeManifoldOptions::hold_still_vertices,
                     "hold the vertices that no keyframe moves (within 1e-3 of their mean edge length) exactly where "
                     "the keyframes have them in every frame, the rest following smoothly (default True)")
      .def_readwrite("carry_small_pieces", &ShapeManifoldOptions::carry_small_pieces,
                     "carry each piece that sits next to a larger one (eyelash cards, eyes) with the larger piece's "
                     "surface there, so that it neither sinks into nor floats off it between keys (default True)");
}

void bind_manifold(py::module_& module) {
  py::class_<ShapeManifold>(module, "ShapeManifold",
                            "Keyframes -> layout -> Delaunay control mesh -> interpolating Loop surface in shape space "
                            "-> 2D domain (paper sections 3-4). A domain point yields n weights c over the keyframes; "
                            "its shape is sum_j c_j F_j, placed on sum_j c_j X_j. preview() calls from several "
                            "threads at once run one after another.")
      .def(py::init(&make_manifold), py::arg("topology"), py::arg("keyframes"),
           py::arg("options") = ShapeManifoldOptions(), py::arg("keyframe_points") = py::none(),
           "keyframes (n, #V, 3), n >= 3; keyframe_points (n, 2) overrides the computed layout, a row of two NaN "
           "keeping that keyframe's computed point. Raises ValueError for fewer than 3 keyframes, wrong shapes, NaN "
           "or coordinates above 1e30 in magnitude (naming the keyframes row), a keyframe_points row with one NaN, "
           "keyframes of identical shape, or a degenerate layout.")
      .def_property_readonly("keyframe_count", &ShapeManifold::keyframe_count)
      .def_property_readonly("features", [](const ShapeManifold& m) { return row_matrix(m.features()); },
                             "(n, 2#E) keyframe features over the edges of welded_topology (a copy)")
      .def_property_readonly("keyframe_points",
                             [](const ShapeManifold& m) { return owning_array(Points2(m.keyframe_points()), {m.keyframe_count(), 2}); },
                             "(n, 2) keyframe positions in the domain")
      .def_property_readonly("control_triangles",
                             [](const ShapeManifold& m) {
                               const Triangles& t = m.control_triangles();
                               return owning_array(Triangles(t), {t.rows(), 3});
                             },
                             "(#T, 3) Delaunay control mesh over the keyframe points")
      .def_property_readonly("surface", &ShapeManifold::surface, py::return_value_policy::reference_internal)
      .def_property_readonly("domain", &ShapeManifold::domain, py::return_value_policy::reference_internal)
      .def_property_readonly("topology", &ShapeManifold::topology, py::return_value_policy::reference_internal,
                             "the connectivity of the keyframes, as given")
      .def_property_readonly("welded_topology", &ShapeManifold::welded_topology, py::return_value_policy::reference_internal,
                             "the connectivity the manifold works on: topology with the vertices that coincide in every "
                             "keyframe joined (the seams of a mesh cut open at its UV seams, doubled vertices on edges of "
                             "no length); features are over its edges")
      .def_property_readonly("seam_vertex_count", &ShapeManifold::seam_vertex_count,
                             "number of vertices joined to another that coincides with them in every keyframe (0: none)")
      .def("weights_at", [](const ShapeManifold& m, const ArrayLike& point) {
             Eigen::VectorXd w = m.weights_at(domain_point(point));
             const py::ssize_t n = w.size();
             return owning_array(std::move(w), {n});
           }, py::arg("point"),
           "(n,) weights over the keyframes at a 2D domain point (outside points snap to the outline).")
      .def("features_for", [](const ShapeManifold& m, const ArrayLike& weights) {
             Eigen::VectorXd f = m.features_for(vector_view(weights, "weights", {"n", m.keyframe_count()}).map);
             const py::ssize_t size = f.size();
             return owning_array(std::move(f), {size});
           }, py::arg("weights"), "(2#E,) features sum_j c_j F_j; where negative weights would flip a triangle "
             "that is thin in the keyframes, its edges are pulled towards the convex blend of the keyframes of positive "
             "weight until its tangent lengths keep half of that blend's (convex blends are never changed).")
      .def("reference_for", [](const ShapeManifold& m, const ArrayLike& weights) {
             Points p = m.reference_for(vector_view(weights, "weights", {"n", m.keyframe_count()}).map);
             const py::ssize_t rows = p.rows();
             return owning_array(std::move(p), {rows, 3});
           }, py::arg("weights"), "(#V, 3) vertex-space blend sum_j c_j X_j.")
      .def("set_reconstruction_options", &ShapeManifold::set_reconstruction_options, py::arg("options"),
           "Changes the reconstruction options of sample() and preview() (preview stays fast) without rebuilding: "
           "the factorisations are kept, warm starts forgotten. Not while another thread samples or previews. "
           "Raises ValueError for options the constructor refuses.")
      .def("preview", &preview, py::arg("point"),
           "Fast, warm-started shape at a 2D domain point: (positions (#V, 3), ReconstructionReport). Releases the GIL.")
      .def("sample", &sample, py::arg("points"), py::arg("threads") = 0, py::arg("cancellation") = nullptr,
           "Frames at (m, 2) domain points with the options' reconstruction mode, on `threads` threads (0: all). "
           "Returns (positions (m, #V, 3), list of m ReconstructionReport). Releases the GIL; a Cancellation "
           "requested meanwhile stops it within a frame or an accurate iteration, raising Cancelled.")
      .def("sample_weights", &sample_weights, py::arg("weights"), py::arg("threads") = 0, py::arg("cancellation") = nullptr,
           "Frames of (m, n) weights over the keyframes, as sample(): shapes sum_j c_j F_j placed on sum_j c_j X_j "
           "(a KeyframeSequence's frames: sample_sequence()). Releases the GIL.")
      .def("preview_weights", &preview_weights, py::arg("weights"),
           "Fast, warm-started shape of (n,) weights: (positions (#V, 3), ReconstructionReport). Releases the GIL.")
      .def("sample_sequence", &sample_sequence, py::arg("sequence"), py::arg("parameters"), py::arg("threads") = 0,
           py::arg("cancellation") = nullptr,
           "Frames of a KeyframeSequence at (m,) parameters, as sample(): its blend_along() of the keyframes' lengths "
           "and angles and of their positions, so that what two consecutive keys agree on stays still between them. "
           "Returns (positions (m, #V, 3), list of m ReconstructionReport). Releases the GIL.")
      .def("preview_sequence", &preview_sequence, py::arg("sequence"), py::arg("parameter"),
           "Fast, warm-started shape of a KeyframeSequence at s, as sample_sequence() blends it: (positions (#V, 3), "
           "ReconstructionReport). Releases the GIL.")

      .def_property_readonly(
          "shape_metric", [](const ShapeManifold& m) { return owning_array(Eigen::MatrixXd(m.shape_metric()),
                                                                         {m.keyframe_count(), m.keyframe_count()}); },
          "(n, n) Gram matrix of the keyframes' shape-change features (layout features, the pieces' placement and the "
          "whole mesh's rigid motion): sqrt(d @ G @ d) is the shape change of a weight step d")
      .def("even_speed", &ShapeManifold::even_speed, py::arg("sequence"),
           "The KeyframeSequence with each key's velocity evened out by the keyframes' vertex motion "
           "(KeyframeSequence.with_even_speed under the Gram matrix of their positions): where the sequence turns "
           "at a key, as a cycle's keys do, its motion would otherwise slow there and rush between (distinct poses then "
           "rush through their keys; --even-speed). Raises ValueError for a sequence over another number of keyframes.")
      .def(
          "sequence_parameters",
          [](const ShapeManifold& m, const KeyframeSequence& sequence, int count, PathSpacing spacing) {
            return vector_array(m.sequence_parameters(sequence, count, spacing));
          },
          py::arg("sequence"), py::arg("count"), py::arg("spacing") = PathSpacing::Parameter,
          "(count,) parameters of a KeyframeSequence in equal steps of s, of its drawn domain curve (ArcLength) "
          "or of shape change (ShapeChange).")
      .def(
          "path_parameters",
          [](const ShapeManifold& m, const InterpolatingSpline& path, int count, PathSpacing spacing) {
            return vector_array(m.path_parameters(path, count, spacing));
          },
          py::arg("path"), py::arg("count"), py::arg("spacing") = PathSpacing::Parameter,
          "(count,) parameters of a domain path as InterpolatingSpline.sample_parameters(), also by ShapeChange.");
}

}  // namespace

void bind_shape_manifold(py::module_& module) {
  bind_options(module);
  bind_manifold(module);
}

}  // namespace shape_manifold::bindings
