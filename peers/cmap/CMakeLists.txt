# The `cmap` tool. Each command lives in its own source file; add it here.
add_executable(cmap
  main.cpp
  solve_command.cpp
  bench_solve.cpp
  bench_consensus.cpp
  paths.cpp
  eval_command.cpp
  sim_command.cpp
  bench_sim.cpp
  bench_match.cpp
  swarm_command.cpp
  map_command.cpp
)
target_include_directories(cmap PRIVATE ${PROJECT_SOURCE_DIR}/peers)
target_link_libraries(cmap PRIVATE CLI11::CLI11 cmap_warnings cmap_io cmap_graph cmap_consensus nlohmann_json::nlohmann_json cmap_evaluation
  cmap_simulation cmap_swarm)
target_link_libraries(cmap PRIVATE cmap_matching cmap_mapping)
