/// @file bind_keyframe_sequence.cpp
/// KeyframeSequence: keyframes visited in the artist's order, with C2 weights of local support.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/keyframe_sequence.h"

#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace shape_manifold::bindings {
namespace {

KeyframeSequence sequence_from(int keyframe_count, const py::object& order, bool closed, const py::object& key_times) {
  const py::array indices = py::array::ensure(order);
  if (!indices || indices.ndim() != 1) throw py::value_error("order must be a 1-D sequence of keyframe indices");
  std::vector<double> times;
  if (!key_times.is_none()) {
    const auto view = vector_view(key_times.cast<ArrayLike>(), "key_times", {"keys", -1});
    times.assign(view.map.data(), view.map.data() + view.map.size());
  }
  return KeyframeSequence(keyframe_count, index_vector(indices, "order"), closed, std::move(times));
}

// Whether the keys sit at the default times 0, 1, 2, ... (the repr then leaves them out).
bool default_times(const KeyframeSequence& sequence) {
  for (std::size_t i = 0; i < sequence.key_times().size(); ++i) {
    if (sequence.key_times()[i] != static_cast<double>(i)) return false;
  }
  return true;
}

std::string sequence_repr(const KeyframeSequence& sequence) {
  std::ostringstream text;
  text << "KeyframeSequence(keyframe_count=" << sequence.keyframe_count() << ", order=[";
  for (std::size_t i = 0; i < sequence.order().size(); ++i) text << (i ? ", " : "") << sequence.order()[i];
  text << "], closed=" << (sequence.closed() ? "True" : "False");
  if (!default_times(sequence)) {
    text << ", key_times=[";
    for (std::size_t i = 0; i < sequence.key_times().size(); ++i) text << (i ? ", " : "") << sequence.key_times()[i];
    text << "]";
  }
  text << ")";
  return text.str();
}

}  // namespace

void bind_keyframe_sequence(py::module_& module) {
  py::class_<KeyframeSequence>(
      module, "KeyframeSequence",
      "Keyframes visited in a given order, open or closed. Between keys order[i] and order[i+1] only "
      "order[i-1] .. order[i+2] carry weight (a quintic Hermite blend with Catmull-Rom velocities and central "
      "second differences, in time: C2 and interpolating, whatever the keys' layout). Key order[i] sits at s = i "
      "and at time key_times[i].")
      .def(py::init(&sequence_from), py::arg("keyframe_count"), py::arg("order"), py::arg("closed") = false,
           py::arg("key_times") = py::none(),
           "keyframe_count n; order: keyframe indices in visiting order (at least 2, each in [0, n); a key twice in a "
           "row is a hold; closed: not ending on its first key); key_times: the time (frame) of each key, increasing, "
           "closed with one more entry, the time the cycle is back at its first key (None: key i at time i). "
           "Raises ValueError naming the offending entry.")
      .def_property_readonly(
          "key_times", [](const KeyframeSequence& s) { return vector_array(s.key_times()); },
          "(segment_count + 1,) the time of each key (closed: and of the return to the first)")
      .def("with_even_speed", [](const KeyframeSequence& s, const ArrayLike& metric, double largest_scale) {
             const auto view = stack_view(metric, "metric", {{"n", s.keyframe_count()}, {"n", s.keyframe_count()}});
             return s.with_even_speed(Eigen::MatrixXd(view.map), largest_scale);
           },
           py::arg("metric"), py::arg("largest_scale") = 2.0,
           "This sequence with each key's velocity lengthened, where the sequence turns there, to the speed of its two "
           "chords under the (n, n) metric (sqrt(d^T G d) the length of a step d of the weights, e.g. "
           "ShapeManifold.shape_metric), by at most largest_scale: a turning sequence otherwise slows at every key. "
           "Raises ValueError for a metric of another shape or largest_scale < 1.")
      .def(
          "parameters_at_times",
          [](const KeyframeSequence& s, const ArrayLike& times) {
            const auto view = vector_view(times, "times", {"m", -1});
            return vector_array(s.parameters_at_times({view.map.data(), view.map.data() + view.map.size()}));
          },
          py::arg("times"),
          "(m,) parameters s of (m,) times: key i's time gives s = i, times within a segment s in proportion. Raises "
          "ValueError for a time outside [key_times[0], key_times[-1]].")
      .def_property_readonly("keyframe_count", &KeyframeSequence::keyframe_count, "number of keyframes n")
      .def_property_readonly(
          "order", [](const KeyframeSequence& s) { return std::vector<int>(s.order()); }, "keyframe indices in order")
      .def_property_readonly("closed", &KeyframeSequence::closed, "whether the last key runs back to the first")
      .def_property_readonly("segment_count", &KeyframeSequence::segment_count,
                             "segments: len(order) - 1 open, len(order) closed")
      .def(
          "weights_at",
          [](const KeyframeSequence& s, double parameter) {
            Eigen::VectorXd weights = s.weights(parameter);
            const py::ssize_t n = weights.size();
            return owning_array(std::move(weights), {n});
          },
          py::arg("parameter"), "(n,) weights (sum 1) at s. Raises ValueError outside [0, segment_count].")
      .def(
          "weights_along",
          [](const KeyframeSequence& s, const ArrayLike& parameters) {
            RowMatrix weights = s.weights(parameters_from(parameters));
            const py::ssize_t rows = weights.rows(), cols = weights.cols();
            return owning_array(std::move(weights), {rows, cols});
          },
          py::arg("parameters"), "(m, n) weights at (m,) parameters. Raises ValueError as weights_at().")
      .def(
          "blend_along",
          [](const KeyframeSequence& s, const ArrayLike& parameters, const ArrayLike& values, int group, double still_ratio) {
            const auto rows = stack_view(values, "values", {{"n", s.keyframe_count()}, {"D", -1}});
            RowMatrix blended = s.blend(parameters_from(parameters), rows.map, group, still_ratio);
            const py::ssize_t m = blended.rows(), D = blended.cols();
            return owning_array(std::move(blended), {m, D});
          },
          py::arg("parameters"), py::arg("values"), py::arg("group") = 1,
          py::arg("still_ratio") = KeyframeSequence::kStillRatio,
          "(m, D) blends of the keyframes' (n, D) values at (m,) parameters, each group of `group` consecutive columns "
          "(3: a vertex's coordinates, its change measured as a distance) on its own: as weights_along() @ values, "
          "except that where a group changes over one segment next to a key by less than still_ratio times its change "
          "over the other, its velocity and acceleration there shrink smoothly with the ratio (0 for no change, so "
          "that what two consecutive keys agree on stays still between them; near 0.3, no crease where a key's "
          "change fades out). Raises ValueError on wrong shapes, a NaN or an "
          "infinite value, a group that does not divide D, a negative still_ratio or a parameter outside "
          "[0, segment_count].")
      .def(
          "parameters_per_segment",
          [](const KeyframeSequence& s, int frames_per_segment) {
            return vector_array(s.parameters_per_segment(frames_per_segment));
          },
          py::arg("frames_per_segment"),
          "(segment_count * m (+ 1 if open),) parameters, m equal steps a segment: key i is exactly entry i * m.")
      .def(
          "sample_parameters",
          [](const KeyframeSequence& s, int count) { return vector_array(s.sample_parameters(count)); },
          py::arg("count"),
          "(count,) parameters in equal steps of time (closed: one step short of the start, to loop cleanly). For "
          "equal steps of shape change or of the drawn curve use ShapeManifold.sequence_parameters().")
      .def("__repr__", &sequence_repr);
}

}  // namespace shape_manifold::bindings
