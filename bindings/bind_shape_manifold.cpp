#include "bindings.h"

namespace shape_manifold::bindings {

void bind_shape_manifold(pybind11::module_& module) { (void)module; }

}  // namespace shape_manifold::bindings
