#include "shape_manifold/shape_domain.h"
