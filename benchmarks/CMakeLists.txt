add_executable(reconstruction_benchmark
  reconstruction_benchmark.cpp
  benchmark_meshes.cpp
)
target_include_directories(reconstruction_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(reconstruction_benchmark PRIVATE shape_manifold_core)

add_executable(manifold_benchmark
  manifold_benchmark.cpp
  benchmark_meshes.cpp
)
target_include_directories(manifold_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(manifold_benchmark PRIVATE shape_manifold)

# The own sparse Cholesky against CHOLMOD on the same matrices. CHOLMOD (SuiteSparse, Debian's
# libsuitesparse-dev) is a dependency of this benchmark alone; Debian 12's SuiteSparse 5.12 ships
# neither a CMake config nor a pkg-config file, so it is imported by hand, and without it only this
# benchmark is left out.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
  add_library(CHOLMOD::cholmod SHARED IMPORTED)
  set_target_properties(CHOLMOD::cholmod PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")
  add_executable(solver_comparison_benchmark
    solver_comparison_benchmark.cpp
    benchmark_meshes.cpp
  )
  # It reaches the solvers' internal headers, as the tests do, to factor their very matrices.
  target_include_directories(solver_comparison_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/native/src)
  target_link_libraries(solver_comparison_benchmark PRIVATE shape_manifold_core CHOLMOD::cholmod)
else()
  message(STATUS "CHOLMOD not found (Debian: libsuitesparse-dev): solver_comparison_benchmark is not built")
endif()

find_package(CGAL CONFIG REQUIRED)   # edge collapse for --decimate
add_executable(sweep_benchmark
  sweep_benchmark.cpp
  benchmark_meshes.cpp
  pose_set_decimation.cpp
)
# It counts the vertex rings two poses close differently through the core's internal ring walk.
target_include_directories(sweep_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/native/src)
target_link_libraries(sweep_benchmark PRIVATE shape_manifold CGAL::CGAL)
