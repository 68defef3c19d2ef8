# The tool's path and output-directory helpers: a library of their own so
# that tests/peers can test them without the tool.
cmap_library(cmap_cli_paths SOURCES paths.cpp DEPS cmap_common cmap_io PRIVATE_DEPS fmt::fmt)
target_include_directories(cmap_cli_paths PUBLIC ${PROJECT_SOURCE_DIR}/peers)

# The `cmap` tool. Each command lives in its own source file; add it here.
add_executable(cmap
  main.cpp
  solve_command.cpp
  bench_solve.cpp
  bench_consensus.cpp
  bench_consensus_docs.cpp
  eval_command.cpp
  sim_command.cpp
  bench_sim.cpp
  bench_match.cpp
  swarm_command.cpp
  map_command.cpp
  report_command.cpp
  team_map.cpp
  bench_record.cpp
  bench_swarm.cpp
  bench_security.cpp
  bench_import.cpp
  import_kitti.cpp
  import_rosbag.cpp
  replay_command.cpp
  keys_command.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
)
target_include_directories(cmap PRIVATE ${PROJECT_SOURCE_DIR}/peers)
target_link_libraries(cmap PRIVATE CLI11::CLI11 cmap_warnings cmap_io cmap_graph cmap_consensus nlohmann_json::nlohmann_json cmap_evaluation
  cmap_simulation cmap_swarm)
target_link_libraries(cmap PRIVATE cmap_matching cmap_mapping cmap_map cmap_cli_paths cmap_outliers cmap_report
  cmap_importers cmap_rosbag_import cmap_ros2 cmap_security)

# The commit benchmark tables cite (cmap/build_info.h), refreshed at every
# build but rewritten only when it changes.
add_custom_target(cmap_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp -P ${PROJECT_SOURCE_DIR}/cmake/WriteBuildInfo.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
  COMMENT "cmap: recording the source commit")
add_dependencies(cmap cmap_build_info)
