# The Python extension shape_manifold._native: type conversions only, every algorithm lives in the core.
# Built for the interpreter given as -DPython_EXECUTABLE (normally /usr/bin/python3, which Blender runs).
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_native
  module.cpp
  bind_cancellation.cpp
  bind_mesh_topology.cpp
  bind_mesh_features.cpp
  bind_mesh_reconstruction.cpp
  bind_shell_energy.cpp
  bind_rigid_alignment.cpp
  bind_mesh_io.cpp
  bind_shape_layout.cpp
  bind_loop_surface.cpp
  bind_bspline_path.cpp
  bind_keyframe_sequence.cpp
  bind_path_ease.cpp
  bind_shape_manifold.cpp
)
target_link_libraries(_native PRIVATE shape_manifold)
target_compile_options(_native PRIVATE -Wall -Wextra)
# Inside the package, so that `import shape_manifold` finds it with python/ on sys.path, no install step.
# A second build (the sanitized one) puts its module in a copy of the package instead.
set(SHAPE_MANIFOLD_PACKAGE_DIR "${PROJECT_SOURCE_DIR}/python/shape_manifold" CACHE PATH
    "Folder of the shape_manifold package that receives the built module")
set_target_properties(_native PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${SHAPE_MANIFOLD_PACKAGE_DIR}")
