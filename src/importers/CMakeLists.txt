# Importers of real recordings into the CMAP dataset format (docs/DATASET.md, "Importing real
# recordings"). Their own folder because they use the simulator's odometry model, and
# cmap_simulation itself depends on cmap_dataset in io/.
cmap_library(cmap_importers
  SOURCES kitti_sequence.cpp kitti_import.cpp
  DEPS cmap_dataset cmap_simulation cmap_io cmap_geometry cmap_common fmt::fmt)
