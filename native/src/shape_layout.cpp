#include "shape_manifold/shape_layout.h"
