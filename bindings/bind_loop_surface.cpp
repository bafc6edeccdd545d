#include "bindings.h"

namespace shape_manifold::bindings {

void bind_loop_surface(pybind11::module_& module) { (void)module; }

}  // namespace shape_manifold::bindings
