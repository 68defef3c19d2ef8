cmap_library(cmap_io
  SOURCES trajectory_io.cpp
  DEPS cmap_graph fmt::fmt)
