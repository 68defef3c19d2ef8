# Debian 12's ROS 1 bag reader (librosbag-storage-dev) and the message headers of
# libsensor-msgs-dev, libnav-msgs-dev, libgeometry-msgs-dev and libtf2-msgs-dev, as one
# INTERFACE target `cmap_ros1`; CMAP_ROS1_FOUND tells whether all of it is there
# (scripts/deps.sh installs it).
#
# Found by hand rather than with pkg-config or the packages' own config files: Debian
# builds rosbag_storage against ROS 2's pluginlib, so rosbag_storage.pc requires a
# pluginlib.pc that no package ships, and the catkin config files need catkin. bag.h
# includes pluginlib, which brings class_loader, rcpputils, rcutils and ament_index_cpp
# headers, each installed one folder deeper than its include name (ROS 2 layout).
#
# The message headers spell std::allocator<void>::rebind, gone in C++20: code that
# includes them must be compiled as C++17 (cmap_ros1_cxx17 below).

set(CMAP_ROS1_FOUND TRUE)
set(_cmap_ros1_includes)
set(_cmap_ros1_missing)

# name;header it must find;suffix under /usr/include
set(_cmap_ros1_headers
    "rosbag|rosbag/bag.h|"
    "pluginlib|pluginlib/class_loader.hpp|pluginlib"
    "class_loader|class_loader/class_loader.hpp|class_loader"
    "rcpputils|rcpputils/shared_library.hpp|rcpputils"
    "rcutils|rcutils/types.h|rcutils"
    "ament_index_cpp|ament_index_cpp/get_package_prefix.hpp|ament_index_cpp"
    "sensor_msgs|sensor_msgs/PointCloud2.h|"
    "nav_msgs|nav_msgs/Odometry.h|"
    "geometry_msgs|geometry_msgs/PoseWithCovarianceStamped.h|"
    "tf2_msgs|tf2_msgs/TFMessage.h|")
foreach(entry IN LISTS _cmap_ros1_headers)
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 header)
  list(GET parts 2 suffix)
  find_path(CMAP_ROS1_${name}_INCLUDE_DIR ${header} PATH_SUFFIXES ${suffix})
  if(CMAP_ROS1_${name}_INCLUDE_DIR)
    list(APPEND _cmap_ros1_includes ${CMAP_ROS1_${name}_INCLUDE_DIR})
  else()
    list(APPEND _cmap_ros1_missing ${header})
  endif()
endforeach()

set(_cmap_ros1_libraries)
foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge boost_filesystem)
  find_library(CMAP_ROS1_${lib}_LIBRARY ${lib})
  if(CMAP_ROS1_${lib}_LIBRARY)
    list(APPEND _cmap_ros1_libraries ${CMAP_ROS1_${lib}_LIBRARY})
  else()
    list(APPEND _cmap_ros1_missing lib${lib})
  endif()
endforeach()

if(_cmap_ros1_missing)
  set(CMAP_ROS1_FOUND FALSE)
  list(JOIN _cmap_ros1_missing ", " _cmap_ros1_missing_text)
  message(WARNING "ROS 1 bag support missing (${_cmap_ros1_missing_text}): `cmap import rosbag` "
                  "will only report that; run scripts/deps.sh and re-run cmake")
else()
  list(REMOVE_DUPLICATES _cmap_ros1_includes)
  add_library(cmap_ros1 INTERFACE)
  target_include_directories(cmap_ros1 SYSTEM INTERFACE ${_cmap_ros1_includes})
  target_link_libraries(cmap_ros1 INTERFACE ${_cmap_ros1_libraries})
endif()

# cmap_ros1_cxx17(TARGET): compiles TARGET, which includes ROS 1 headers, as C++17.
function(cmap_ros1_cxx17 target)
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
endfunction()
