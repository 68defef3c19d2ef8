cmap_library(cmap_geometry SOURCES so3.cpp pose3.cpp DEPS Eigen3::Eigen)
