# libFuzzer targets (Clang; configure with SHAPE_MANIFOLD_BUILD_FUZZERS=ON, which also instruments the
# libraries they call). Each turns bytes into what a caller gives the core and aborts on anything but
# the documented refusals; scripts/test_sanitizers.sh runs each over fuzz/corpus/<name>/ for a while.
function(shape_manifold_fuzzer name library)
  add_executable(${name}_fuzzer ${name}_fuzzer.cpp)
  target_include_directories(${name}_fuzzer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name}_fuzzer PRIVATE ${library})
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
endfunction()

shape_manifold_fuzzer(read_mesh shape_manifold_core)
shape_manifold_fuzzer(topology shape_manifold_core)
shape_manifold_fuzzer(reconstruct shape_manifold_core)
shape_manifold_fuzzer(locate shape_manifold)
