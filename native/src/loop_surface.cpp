#include "shape_manifold/loop_surface.h"
