# Submap matching (issue 6). PCL stays private: the public headers of
# cmap_matching are PCL-free, and only preprocess, keypoints, descriptors,
# nearest_neighbors and scan_io include it. Component targets only;
# ${PCL_LIBRARIES} would drag in all of VTK.
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters features keypoints registration search
             kdtree sample_consensus)
# FLANN's headers, instantiated here (see PCL_NO_PRECOMPILE below), call LZ4.
find_library(CMAP_LZ4_LIBRARY lz4 REQUIRED)

cmap_library(cmap_matching
  SOURCES
    types.cpp
    options.cpp
    options_yaml.cpp
    preprocess.cpp
    keypoints.cpp
    descriptors.cpp
    landmark_store.cpp
    correspondences.cpp
    rigid_estimation.cpp
    nearest_neighbors.cpp
    icp.cpp
    constraint.cpp
    submap_matcher.cpp
    scan_io.cpp
    registration_eval.cpp
  DEPS cmap_common cmap_geometry cmap_graph Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp pcl_common pcl_io pcl_filters pcl_features pcl_keypoints pcl_search
               pcl_kdtree FLANN::FLANN ${CMAP_LZ4_LIBRARY})
# PCL's headers are third-party: included as SYSTEM so its warnings stay out of ours.
target_include_directories(cmap_matching SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# Debian's precompiled k-d tree search (KdTreeFLANN, behind every PCL search)
# enters an OpenMP region per query: two futex syscalls, 3.1 us instead of
# 0.37 us for a nearest-neighbour query. nearest_neighbors.cpp instantiates
# KdTreeFLANN<PointXYZ> from PCL's headers (without -fopenmp); the linker then
# binds every PCL search in the program, ours and libpcl_*'s, to that copy.
# Only that file: instantiating e.g. SHOT's static colour tables outside
# libpcl_features crashes that library's static initialisation.
set_source_files_properties(nearest_neighbors.cpp PROPERTIES COMPILE_DEFINITIONS PCL_NO_PRECOMPILE)
