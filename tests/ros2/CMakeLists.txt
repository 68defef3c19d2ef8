# ROS 2 on the wire (peers/ros2, idl/ros2). The wire test runs node with the npm packages
# that scripts/deps.sh installs into tests/ros2/node_modules (never committed).
cmap_test(ros2_wire_test wire_test.cpp DEPS cmap_ros2_idl nlohmann_json::nlohmann_json)
target_sources(ros2_wire_test PRIVATE wire_samples.cpp)
cmap_test(ros2_conversions_test conversions_test.cpp DEPS cmap_ros2 cmap_ros2_idl)
cmap_test(ros2_stamp_order_test stamp_order_test.cpp DEPS cmap_ros2)
# In-process publishers and subscribers on DDS domains 210..214 (loopback only).
cmap_test(ros2_robot_subscriber_test robot_subscriber_test.cpp DEPS cmap_ros2 cmap_ros2_idl)
# Multi-process: runs build/bin/cmap replay on DDS domains 171 and 174 (loopback only).
cmap_test(ros2_replay_test replay_test.cpp DEPS cmap_ros2_idl cmap_dataset cmap_swarm cmap_simulation)
add_dependencies(ros2_replay_test cmap)
# cmap-peer --live as a process, fed malformed ROS 2 messages among good ones (domain 223).
cmap_test(ros2_live_peer_test live_peer_test.cpp DEPS cmap_swarm cmap_ros2 cmap_ros2_idl cmap_dataset
          nlohmann_json::nlohmann_json)
add_dependencies(ros2_live_peer_test cmap-peer)
