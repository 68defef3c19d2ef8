# add_subdirectory(cmap)
