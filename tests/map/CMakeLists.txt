cmap_test(map_chunk_test map_chunk_test.cpp DEPS cmap_map)
cmap_test(voxel_map_test voxel_map_test.cpp DEPS cmap_map)
cmap_test(elevation_map_test elevation_map_test.cpp DEPS cmap_map)
cmap_test(map_io_test map_io_test.cpp DEPS cmap_map GDAL::GDAL)
