cmap_library(cmap_evaluation
  SOURCES association.cpp alignment.cpp relative_pose_error.cpp trajectory_metrics.cpp plots.cpp gnuplot.cpp team_accuracy.cpp
  DEPS cmap_io cmap_dataset cmap_geometry cmap_common fmt::fmt)
