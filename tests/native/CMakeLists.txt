find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# The real pose sets the tests read when the folder exists (they skip with a message when it does not).
set(SHAPE_MANIFOLD_DATASETS "${PROJECT_SOURCE_DIR}/../shared/datasets" CACHE PATH
    "Folder of the real pose sets (lion-poses, horse-gallop, ...) the tests read when it exists")

add_executable(shape_manifold_tests
  test_support.cpp
  mesh_topology_test.cpp
  mesh_features_test.cpp
  ring_holonomy_test.cpp
  mesh_io_test.cpp
  rigid_alignment_test.cpp
  shell_energy_test.cpp
  mesh_reconstruction_test.cpp
  accurate_mode_test.cpp
  block_graphs.cpp
  fill_reducing_order_test.cpp
  block_pattern_test.cpp
  strip_product_test.cpp
  block_cholesky_test.cpp
  solver_systems_test.cpp
  position_solver_test.cpp
)
# The solvers' tests reach their internal headers.
target_include_directories(shape_manifold_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/native/src)
target_link_libraries(shape_manifold_tests PRIVATE shape_manifold_core GTest::gtest_main)
target_compile_definitions(shape_manifold_tests PRIVATE SHAPE_MANIFOLD_DATASETS="${SHAPE_MANIFOLD_DATASETS}")
gtest_discover_tests(shape_manifold_tests DISCOVERY_TIMEOUT 60)

# Shape space: one executable per concept family, so each builds without the others.
function(shape_manifold_test name library)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${library} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SHAPE_MANIFOLD_DATASETS="${SHAPE_MANIFOLD_DATASETS}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

shape_manifold_test(layout_tests shape_manifold_layout shape_layout_test.cpp control_mesh_test.cpp layout_relaxation_test.cpp)
shape_manifold_test(surface_tests shape_manifold_surface loop_surface_test.cpp shape_domain_test.cpp)
shape_manifold_test(path_tests shape_manifold_path bspline_path_test.cpp keyframe_sequence_test.cpp path_ease_test.cpp)
shape_manifold_test(manifold_tests shape_manifold test_support.cpp shape_manifold_test.cpp feature_blend_test.cpp piece_anchors_test.cpp seam_weld_test.cpp
                    still_regions_test.cpp)
# The feature blend and the still regions are internal to the manifold.
target_include_directories(manifold_tests PRIVATE ${PROJECT_SOURCE_DIR}/native/src)
