add_subdirectory(cmap)
