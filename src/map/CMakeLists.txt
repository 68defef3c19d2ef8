# The team map (issue 13): chunks, the global voxel cloud, the elevation map,
# their files and their scores. Eigen and CMAP types only in the headers; GDAL
# stays private to map_io_gdal.cpp. GLOBAL so the tests that link cmap_map see
# GDAL::GDAL too.
find_package(GDAL CONFIG REQUIRED GLOBAL)

cmap_library(cmap_map
  SOURCES map_chunk.cpp voxel_map.cpp elevation_map.cpp map_io.cpp map_io_gdal.cpp map_metrics.cpp
          team_map.cpp
  DEPS cmap_dataset cmap_io cmap_graph cmap_geometry cmap_common Eigen3::Eigen
  PRIVATE_DEPS GDAL::GDAL fmt::fmt)
