add_library(shape_manifold_core STATIC
  src/mesh_topology.cpp
  src/mesh_features.cpp
  src/mesh_io.cpp
  src/rigid_alignment.cpp
  src/shell_energy.cpp
  src/shell_solver.cpp
  src/local_triangles.cpp
  src/block_cholesky.cpp
  src/frame_solver.cpp
  src/mesh_reconstruction.cpp
)
target_include_directories(shape_manifold_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(shape_manifold_core PUBLIC Eigen3::Eigen PRIVATE Threads::Threads)
target_compile_options(shape_manifold_core PRIVATE -Wall -Wextra)
