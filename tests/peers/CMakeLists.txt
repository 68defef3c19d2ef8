# Peers over DDS. Every test that opens DDS entities uses its own domain id
# (150..169; the map topics: 156, the team map over DDS: 157; ROS 2: 171..174, tests/ros2 and
# peer_ros2_output_test) and loopback only, so parallel ctest runs never cross-talk.
cmap_test(peers_conversions_test conversions_test.cpp DEPS cmap_dds cmap_dds_idl)
cmap_test(peers_checked_type_test checked_type_test.cpp DEPS cmap_dds cmap_dds_idl)
cmap_test(peers_dds_transport_test dds_transport_test.cpp DEPS cmap_dds cmap_dds_idl)
cmap_test(peers_neighbour_caps_test neighbour_caps_test.cpp DEPS cmap_dds)
cmap_test(peers_dds_security_test dds_security_test.cpp DEPS cmap_dds cmap_dds_idl cmap_security LABELS security)
cmap_test(peers_live_set_test live_set_test.cpp DEPS cmap_dds cmap_dds_idl)
cmap_test(peers_peer_config_test peer_config_test.cpp DEPS cmap_peer cmap_swarm cmap_io)
cmap_test(peers_peer_state_test peer_state_test.cpp DEPS cmap_peer cmap_io)
cmap_test(peers_false_team_matches_test false_team_matches_test.cpp DEPS cmap_peer)
cmap_test(peers_peer_outputs_test peer_outputs_test.cpp DEPS cmap_peer cmap_io)
cmap_test(peers_cli_paths_test cli_paths_test.cpp DEPS cmap_cli_paths)
cmap_test(peers_map_conversions_test map_conversions_test.cpp DEPS cmap_dds cmap_dds_idl)
cmap_test(peers_map_topics_test map_topics_test.cpp DEPS cmap_dds cmap_dds_idl)
cmap_test(peers_peer_map_test peer_map_test.cpp DEPS cmap_peer cmap_io)
cmap_test(peers_swarm_report_test swarm_report_test.cpp DEPS cmap_swarm nlohmann_json::nlohmann_json)
# Multi-process: they run build/bin/cmap-peer.
cmap_test(peers_swarm_test swarm_test.cpp DEPS cmap_swarm cmap_simulation cmap_ros2_idl nlohmann_json::nlohmann_json)
# Serial: kills, pauses and restarts judged by timeouts, which a loaded machine
# (the rest of the suite beside them) stretched past their limits.
cmap_test(peers_peer_faults_test peer_faults_test.cpp DEPS cmap_swarm cmap_dds cmap_dds_idl
          nlohmann_json::nlohmann_json SERIAL)
# The team map over DDS against the in-process one, on a short recording.
cmap_test(peers_team_map_over_dds_test team_map_over_dds_test.cpp DEPS cmap_swarm cmap_peer cmap_simulation
          cmap_mapping cmap_map nlohmann_json::nlohmann_json)
add_dependencies(peers_team_map_over_dds_test cmap-peer)
# PCM over DDS on a spoiled multi-robot g2o folder.
cmap_test(peers_peer_outliers_test peer_outliers_test.cpp DEPS cmap_swarm nlohmann_json::nlohmann_json)
add_dependencies(peers_peer_outliers_test cmap-peer)
add_dependencies(peers_swarm_test cmap-peer cmap)
add_dependencies(peers_peer_faults_test cmap-peer)
# Each peer in a network namespace, faults as nftables rules (domains 176..180, lab 183;
# needs root, iproute2, nftables: scripts/deps.sh installs them).
cmap_test(peers_netns_faults_test netns_faults_test.cpp DEPS cmap_swarm cmap_consensus cmap_io
          nlohmann_json::nlohmann_json LABELS faults SERIAL)
add_dependencies(peers_netns_faults_test cmap-peer)
# ROS 2 outputs of a peer (domains 172, 173), read by a subscriber of tests/ros2.
cmap_test(peers_peer_ros2_output_test peer_ros2_output_test.cpp DEPS cmap_peer cmap_swarm cmap_ros2_idl cmap_io)
add_dependencies(peers_peer_ros2_output_test cmap-peer)
# Runs build/bin/cmap map on a short simulated recording.
cmap_test(peers_map_command_test map_command_test.cpp DEPS cmap_swarm cmap_simulation nlohmann_json::nlohmann_json)
# `cmap map`'s team map end to end: placed three ways, scored and written.
cmap_test(peers_map_command_team_map_test map_command_team_map_test.cpp DEPS cmap_simulation nlohmann_json::nlohmann_json)
add_dependencies(peers_map_command_team_map_test cmap)
add_dependencies(peers_map_command_test cmap cmap-peer)

# A flooding robot against three cmap-peer processes (serial: peak memory and timing).
cmap_test(peers_flood_test flood_test.cpp DEPS cmap_swarm cmap_dds cmap_dds_idl SERIAL LABELS faults)
add_dependencies(peers_flood_test cmap-peer)

# `cmap map` on a team imported from ROS 1 bags against the same team as simulated (issue 14).
if(CMAP_ROS1_FOUND)
  cmap_test(peers_imported_map_test imported_map_test.cpp DEPS cmap_rosbag_import rosbag_fixtures cmap_importers cmap_simulation cmap_dataset cmap_swarm
            nlohmann_json::nlohmann_json)
  add_dependencies(peers_imported_map_test cmap)
endif()
