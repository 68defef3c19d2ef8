cmap_test(kitti_sequence_test kitti_sequence_test.cpp DEPS cmap_importers fmt::fmt)
cmap_test(kitti_import_test kitti_import_test.cpp DEPS cmap_importers fmt::fmt)
