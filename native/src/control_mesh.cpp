#include "shape_manifold/control_mesh.h"
