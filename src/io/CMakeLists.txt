cmap_library(cmap_io
  SOURCES trajectory_io.cpp trajectory_interpolation.cpp key_stamps.cpp g2o_io.cpp
  DEPS cmap_graph fmt::fmt)

# The dataset format (docs/DATASET.md): its own target because it brings yaml-cpp; PCL-free
# on purpose (scans are read and written by hand, see dataset_pcd.cpp).
cmap_library(cmap_dataset
  SOURCES dataset.cpp dataset_pcd.cpp dataset_yaml.cpp
  DEPS cmap_io cmap_geometry cmap_common yaml-cpp fmt::fmt)
