cmap_library(cmap_graph
  SOURCES key.cpp information.cpp covariance.cpp pose_graph.cpp chi2.cpp initialization.cpp pose_graph_solver.cpp robot_subgraph.cpp se3_cost.cpp
  DEPS cmap_common cmap_geometry Ceres::ceres fmt::fmt)
