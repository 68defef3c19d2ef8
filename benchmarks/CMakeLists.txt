# Google Benchmark targets for the hot kernels, one small file per kernel,
# each on synthetic data it builds itself (no dataset needed). They include
# only PCL-free public headers (PCL stays inside cmap_matching), so each is
# a cheap translation unit. Built into build/benchmarks/; see
# docs/ARCHITECTURE.md for how to run them.
find_package(benchmark REQUIRED)

# cmap_benchmark(NAME SOURCE DEPS ...): one benchmark executable.
function(cmap_benchmark name source)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark_main cmap_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)
endfunction()

cmap_benchmark(local_solve_benchmark local_solve_benchmark.cpp DEPS cmap_consensus)
cmap_benchmark(coarse_solve_benchmark coarse_solve_benchmark.cpp DEPS cmap_consensus)
cmap_benchmark(descriptors_benchmark descriptors_benchmark.cpp DEPS cmap_matching cmap_simulation)
cmap_benchmark(icp_benchmark icp_benchmark.cpp DEPS cmap_matching cmap_simulation)
cmap_benchmark(map_benchmark map_benchmark.cpp DEPS cmap_map)
cmap_benchmark(pcm_benchmark pcm_benchmark.cpp DEPS cmap_outliers)

# `cmake --build build --target benchmarks` builds them all.
add_custom_target(benchmarks DEPENDS local_solve_benchmark coarse_solve_benchmark descriptors_benchmark
                                     icp_benchmark map_benchmark pcm_benchmark)
