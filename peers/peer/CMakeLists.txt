# cmap-peer: the per-robot process (issue 4).
cmap_library(cmap_peer
  SOURCES peer_config.cpp peer_state.cpp peer_fingerprint.cpp peer_outputs.cpp peer_map.cpp peer_map_worker.cpp peer_outliers.cpp false_team_matches.cpp
          peer_ros2_output.cpp peer_live_input.cpp peer.cpp peer_playback.cpp
  DEPS cmap_dds cmap_ros2 cmap_consensus cmap_io cmap_graph cmap_mapping cmap_map cmap_outliers
       nlohmann_json::nlohmann_json
  PRIVATE_DEPS cmap_dataset yaml-cpp spdlog::spdlog fmt::fmt)

add_executable(cmap-peer main.cpp)
target_link_libraries(cmap-peer PRIVATE cmap_peer CLI11::CLI11 spdlog::spdlog cmap_warnings)
