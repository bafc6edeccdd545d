# One static library per concept family, its sources in the src/ folder of its layer (core/ and its
# internal solvers/, layout/, surface/, path/, manifold/): the public headers in include/, what they
# expose linked PUBLIC, the heavy dependencies (CGAL, OpenSubdiv) PRIVATE to the sources that use them.
function(shape_manifold_library name)
  cmake_parse_arguments(LIBRARY "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${name} STATIC ${LIBRARY_SOURCES})
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC Eigen3::Eigen ${LIBRARY_PUBLIC} PRIVATE ${LIBRARY_PRIVATE})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
endfunction()

# The core (paper sections 3 and 4.3.2): topology, features, reconstruction.
# METIS 5 (nested dissection for the sparse Cholesky) ships no CMake config in Debian 12: import it.
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
add_library(METIS::metis SHARED IMPORTED)
set_target_properties(METIS::metis PROPERTIES
  IMPORTED_LOCATION "${METIS_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${METIS_INCLUDE_DIR}")
shape_manifold_library(shape_manifold_core
  SOURCES
    src/core/cancellation.cpp
    src/core/mesh_topology.cpp
    src/core/mesh_features.cpp
    src/core/ring_holonomy.cpp
    src/core/mesh_io.cpp
    src/core/blended_placement.cpp
    src/core/rigid_alignment.cpp
    src/core/shell_energy.cpp
    src/core/local_triangles.cpp
    src/core/reference_frames.cpp
    src/core/mesh_reconstruction.cpp
    src/solvers/shell_solver.cpp
    src/solvers/fill_reducing_order.cpp
    src/solvers/block_pattern.cpp
    src/solvers/strip_product.cpp
    src/solvers/block_cholesky.cpp
    src/solvers/frame_solver.cpp
    src/solvers/position_solver.cpp
  PRIVATE Threads::Threads METIS::metis)

# Shape space (paper sections 3 to 4.3.1): layout of keyframes, control mesh, Loop surface, domain,
# paths, and the manifold object tying them to the core.
find_package(CGAL CONFIG REQUIRED)
# Debian 12's OpenSubdivConfig.cmake names a static library that the package does not ship, so
# find_package(OpenSubdiv CONFIG) fails there; import the shared CPU library it does ship.
find_library(OPENSUBDIV_CPU_LIBRARY osdCPU REQUIRED)
find_path(OPENSUBDIV_INCLUDE_DIR opensubdiv/version.h REQUIRED)
add_library(OpenSubdiv::osdCPU SHARED IMPORTED)
set_target_properties(OpenSubdiv::osdCPU PROPERTIES
  IMPORTED_LOCATION "${OPENSUBDIV_CPU_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${OPENSUBDIV_INCLUDE_DIR}")

shape_manifold_library(shape_manifold_layout
  SOURCES src/layout/shape_layout.cpp src/layout/control_mesh.cpp src/layout/layout_relaxation.cpp
  PUBLIC shape_manifold_core
  PRIVATE CGAL::CGAL)
shape_manifold_library(shape_manifold_surface
  SOURCES src/surface/loop_surface.cpp src/surface/shape_domain.cpp
  PUBLIC shape_manifold_core
  PRIVATE OpenSubdiv::osdCPU)
shape_manifold_library(shape_manifold_path
  SOURCES src/path/bspline_path.cpp src/path/keyframe_sequence.cpp src/path/path_ease.cpp
  PUBLIC shape_manifold_core)
shape_manifold_library(shape_manifold
  SOURCES src/manifold/shape_manifold.cpp src/manifold/feature_blend.cpp src/manifold/piece_anchors.cpp src/manifold/seam_weld.cpp
          src/manifold/still_regions.cpp
  PUBLIC shape_manifold_core shape_manifold_layout shape_manifold_surface shape_manifold_path
  PRIVATE Threads::Threads)
