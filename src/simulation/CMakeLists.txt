# The multi-robot lunar simulation (docs/DATASET.md describes what it writes).
cmap_library(cmap_simulation
  SOURCES solids.cpp scene.cpp world.cpp sensors.cpp trajectory.cpp odometry.cpp
          detections.cpp recording.cpp scenario.cpp groundtruth_elevation.cpp simulator.cpp
  DEPS cmap_map cmap_dataset cmap_io cmap_geometry cmap_common Eigen3::Eigen yaml-cpp fmt::fmt Threads::Threads)
