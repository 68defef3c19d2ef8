cmap_test(trajectory_io_test trajectory_io_test.cpp DEPS cmap_io)
