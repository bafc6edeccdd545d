find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

add_executable(shape_manifold_tests
  test_support.cpp
  mesh_topology_test.cpp
  mesh_features_test.cpp
  mesh_io_test.cpp
  rigid_alignment_test.cpp
  shell_energy_test.cpp
  mesh_reconstruction_test.cpp
)
target_include_directories(shape_manifold_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shape_manifold_tests PRIVATE shape_manifold_core GTest::gtest_main)
target_compile_definitions(shape_manifold_tests PRIVATE
  SHAPE_MANIFOLD_DATASETS="${PROJECT_SOURCE_DIR}/../shared/datasets")
gtest_discover_tests(shape_manifold_tests DISCOVERY_TIMEOUT 60)
