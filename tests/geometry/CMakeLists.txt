cmap_test(so3_test so3_test.cpp DEPS cmap_geometry)
cmap_test(pose3_test pose3_test.cpp DEPS cmap_geometry)
