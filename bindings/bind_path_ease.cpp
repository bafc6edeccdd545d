/// @file bind_path_ease.cpp
/// ease_path_ends: an open path's frames retimed to start and stop at rest, every key on its frame.

#include "bindings.h"
#include "numpy_conversion.h"

#include "shape_manifold/path_ease.h"

namespace shape_manifold::bindings {

void bind_path_ease(py::module_& module) {
  module.def(
      "ease_path_ends",
      [](const ArrayLike& parameters, int segment_count) {
        return vector_array(ease_path_ends(parameters_from(parameters), segment_count));
      },
      py::arg("parameters"), py::arg("segment_count"),
      "(m,) parameters of an open path's frames (a KeyframeSequence's or an InterpolatingSpline's, key i at "
      "s = i) retimed to start from rest and come to rest: the first and last segments ease in and out, every "
      "key keeps its parameter and the motion stays C2. Raises ValueError if segment_count < 1 or a parameter "
      "is not a finite number in [0, segment_count].");
}

}  // namespace shape_manifold::bindings
