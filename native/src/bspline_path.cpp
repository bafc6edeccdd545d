#include "shape_manifold/bspline_path.h"
