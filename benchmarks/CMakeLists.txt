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

add_executable(sweep_benchmark
  sweep_benchmark.cpp
  benchmark_meshes.cpp
)
target_include_directories(sweep_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sweep_benchmark PRIVATE shape_manifold_core)
