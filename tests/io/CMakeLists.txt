cmap_test(trajectory_io_test trajectory_io_test.cpp DEPS cmap_io)
cmap_test(dataset_test dataset_test.cpp DEPS cmap_dataset)
cmap_test(dataset_pcd_test dataset_pcd_test.cpp DEPS cmap_dataset)
cmap_test(dataset_yaml_test dataset_yaml_test.cpp DEPS cmap_dataset yaml-cpp)
cmap_test(g2o_io_test g2o_io_test.cpp DEPS cmap_io)
# Its bags are written with Debian's rosbag writer by a helper of its own (C++17 for the
# ROS message headers); only where the importer is real.
if(CMAP_ROS1_FOUND)
  add_library(rosbag_fixtures STATIC rosbag_fixtures.cpp)
  target_link_libraries(rosbag_fixtures PUBLIC cmap_dataset cmap_rosbag_import PRIVATE cmap_ros1 cmap_warnings)
  cmap_ros1_cxx17(rosbag_fixtures)
  cmap_test(rosbag_import_test rosbag_import_test.cpp DEPS cmap_rosbag_import cmap_simulation rosbag_fixtures)
endif()
