#include "bindings.h"

#include "shape_manifold/cancellation.h"

namespace py = pybind11;

namespace shape_manifold::bindings {

void bind_cancellation(py::module_& module) {
  py::register_exception<Cancelled>(module, "Cancelled").attr("__doc__") =
      "Raised by a computation whose Cancellation was requested: what it had computed is dropped.";
  py::class_<Cancellation>(module, "Cancellation",
                           "A request to stop frames being solved, from another thread (an Esc, a Ctrl+C): give it as "
                           "`cancellation` to ShapeManifold.sample(), sample_weights(), sample_sequence(), "
                           "Reconstructor.reconstruct() or reconstruct_sequence(), which release the GIL; request() "
                           "then stops them within a frame or an accurate-mode iteration, raising Cancelled.")
      .def(py::init<>())
      .def("request", &Cancellation::request, "Asks every computation given this to stop (from any thread, at any time).")
      .def_property_readonly("requested", &Cancellation::requested, "Whether request() has been called.");
}

}  // namespace shape_manifold::bindings
