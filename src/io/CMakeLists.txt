cmap_library(cmap_io
  SOURCES trajectory_io.cpp trajectory_interpolation.cpp key_stamps.cpp g2o_io.cpp
  DEPS cmap_graph fmt::fmt)

# The dataset format (docs/DATASET.md): its own target because it brings yaml-cpp; PCL-free
# on purpose (scans are read and written by hand, see dataset_pcd.cpp).
cmap_library(cmap_dataset
  SOURCES dataset.cpp dataset_pcd.cpp dataset_yaml.cpp
  DEPS cmap_io cmap_geometry cmap_common yaml-cpp fmt::fmt)

# `cmap import rosbag` (rosbag_import.h): ROS 1 headers stay inside this library (PRIVATE,
# C++17 for them); without them it builds a stand-in that reports what is missing.
if(CMAP_ROS1_FOUND)
  cmap_library(cmap_rosbag_import
    SOURCES rosbag_import.cpp rosbag_convert.cpp rosbag_write.cpp
    DEPS cmap_dataset cmap_geometry cmap_common
    PRIVATE_DEPS cmap_ros1 fmt::fmt)
  cmap_ros1_cxx17(cmap_rosbag_import)
else()
  cmap_library(cmap_rosbag_import
    SOURCES rosbag_import_unavailable.cpp
    DEPS cmap_dataset cmap_geometry cmap_common)
endif()
