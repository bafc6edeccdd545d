#include "shape_manifold/cancellation.h"

namespace shape_manifold {

const char* Cancelled::what() const noexcept { return "the computation was cancelled"; }

}  // namespace shape_manifold
