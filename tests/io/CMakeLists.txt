cmap_test(trajectory_io_test trajectory_io_test.cpp DEPS cmap_io)
cmap_test(dataset_test dataset_test.cpp DEPS cmap_dataset)
cmap_test(g2o_io_test g2o_io_test.cpp DEPS cmap_io)
