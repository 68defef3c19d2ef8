# The team launcher behind `cmap swarm` (issue 4).
cmap_library(cmap_swarm
  SOURCES scenario.cpp process.cpp network_lab.cpp team_data.cpp launcher.cpp swarm_report.cpp
  DEPS cmap_peer cmap_dds cmap_consensus cmap_io cmap_dataset cmap_graph cmap_evaluation cmap_security
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)
