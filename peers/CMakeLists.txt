add_subdirectory(cmap)
add_subdirectory(dds)
