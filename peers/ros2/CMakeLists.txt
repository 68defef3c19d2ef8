# ROS 2 on the wire (docs/ROS2.md): ROS 2 Humble's message types generated from
# idl/ros2 with fastddsgen -typeros2 (DDS type names pkg::msg::dds_::Type_), and the
# adapters between them and CMAP's plain types. Like peers/dds, the generated types stay
# inside peers/: cmap_ros2 links them PRIVATE and its public headers name none of them.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(CMAP_ROS2_IDL_DIR ${PROJECT_SOURCE_DIR}/idl/ros2)
# In include order: each file includes the ones before it.
set(CMAP_ROS2_IDL_NAMES builtin_interfaces std_msgs geometry_msgs sensor_msgs nav_msgs tf2_msgs)
set(CMAP_ROS2_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(ros2_idl_files "")
set(ros2_idl_outputs "")
foreach(name IN LISTS CMAP_ROS2_IDL_NAMES)
  list(APPEND ros2_idl_files ${CMAP_ROS2_IDL_DIR}/${name}.idl)
  list(APPEND ros2_idl_outputs ${CMAP_ROS2_GEN_DIR}/${name}.h ${CMAP_ROS2_GEN_DIR}/${name}.cxx
              ${CMAP_ROS2_GEN_DIR}/${name}PubSubTypes.h ${CMAP_ROS2_GEN_DIR}/${name}PubSubTypes.cxx)
endforeach()
# -typeros2 names the DDS types as ROS 2 does; the C++ classes stay pkg::msg::Type.
add_custom_command(
  OUTPUT ${ros2_idl_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAP_ROS2_GEN_DIR}
  COMMAND ${FASTDDSGEN} -typeros2 -cs -replace -d ${CMAP_ROS2_GEN_DIR} -I ${CMAP_ROS2_IDL_DIR}
          ${ros2_idl_files}
  DEPENDS ${ros2_idl_files}
  COMMENT "fastddsgen -typeros2: ${CMAP_ROS2_IDL_NAMES}"
  VERBATIM)

# Generated code: compiled without the project's warnings, included as SYSTEM.
add_library(cmap_ros2_idl STATIC ${ros2_idl_outputs})
target_include_directories(cmap_ros2_idl SYSTEM PUBLIC ${CMAP_ROS2_GEN_DIR})
target_link_libraries(cmap_ros2_idl PUBLIC fastrtps fastcdr)

# The adapters: ROS 2 messages <-> CMAP's plain types (conversions.h, internal) and the
# publishers of a robot's topics.
cmap_library(cmap_ros2
  SOURCES conversions.cpp ros2_qos.cpp ros2_participant.cpp robot_publisher.cpp
          robot_subscriber.cpp peer_publisher.cpp topics.cpp replay.cpp stamp_order.cpp
  DEPS cmap_dataset cmap_io cmap_geometry cmap_common
  PRIVATE_DEPS cmap_ros2_idl fmt::fmt)
