# From a robot's recording to its share of the team pose graph (issue 6).
# PCL-free: matching keeps PCL behind its own headers.
cmap_library(cmap_mapping
  SOURCES robot_front_end.cpp vertex_chooser.cpp scan_odometry.cpp front_end_yaml.cpp keyframe_chunks.cpp
  DEPS cmap_matching cmap_map cmap_dataset cmap_graph cmap_geometry cmap_common fmt::fmt
  PRIVATE_DEPS yaml-cpp)
