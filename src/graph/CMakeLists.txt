cmap_library(cmap_graph
  SOURCES key.cpp information.cpp pose_graph.cpp
  DEPS cmap_common cmap_geometry)
