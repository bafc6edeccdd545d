#include "shape_manifold/shape_manifold.h"
