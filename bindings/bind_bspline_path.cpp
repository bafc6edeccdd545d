#include "bindings.h"

namespace shape_manifold::bindings {

void bind_bspline_path(pybind11::module_& module) { (void)module; }

}  // namespace shape_manifold::bindings
