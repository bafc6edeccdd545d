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

# Shape space (paper sections 3 to 4.3.1): layout of keyframes, control mesh, Loop surface, domain,
# paths, and the manifold object tying them to the core. One target per concept family, so that the
# heavy dependencies (CGAL, OpenSubdiv) stay private to the sources that use them.
find_package(CGAL CONFIG REQUIRED)
# Debian 12's OpenSubdivConfig.cmake names a static library that the package does not ship, so
# find_package(OpenSubdiv CONFIG) fails there; import the shared CPU library it does ship.
find_library(OPENSUBDIV_CPU_LIBRARY osdCPU REQUIRED)
find_path(OPENSUBDIV_INCLUDE_DIR opensubdiv/version.h REQUIRED)
add_library(OpenSubdiv::osdCPU SHARED IMPORTED)
set_target_properties(OpenSubdiv::osdCPU PROPERTIES
  IMPORTED_LOCATION "${OPENSUBDIV_CPU_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${OPENSUBDIV_INCLUDE_DIR}")

add_library(shape_manifold_layout STATIC
  src/shape_layout.cpp
  src/control_mesh.cpp
)
target_include_directories(shape_manifold_layout PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(shape_manifold_layout PUBLIC Eigen3::Eigen shape_manifold_core PRIVATE CGAL::CGAL)
target_compile_options(shape_manifold_layout PRIVATE -Wall -Wextra)

add_library(shape_manifold_surface STATIC
  src/loop_surface.cpp
  src/shape_domain.cpp
)
target_include_directories(shape_manifold_surface PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(shape_manifold_surface PUBLIC Eigen3::Eigen shape_manifold_core PRIVATE OpenSubdiv::osdCPU)
target_compile_options(shape_manifold_surface PRIVATE -Wall -Wextra)

add_library(shape_manifold_path STATIC
  src/bspline_path.cpp
)
target_include_directories(shape_manifold_path PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(shape_manifold_path PUBLIC Eigen3::Eigen shape_manifold_core)
target_compile_options(shape_manifold_path PRIVATE -Wall -Wextra)

add_library(shape_manifold STATIC
  src/shape_manifold.cpp
)
target_include_directories(shape_manifold PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(shape_manifold PUBLIC shape_manifold_core shape_manifold_layout shape_manifold_surface
                      shape_manifold_path PRIVATE Threads::Threads)
target_compile_options(shape_manifold PRIVATE -Wall -Wextra)
