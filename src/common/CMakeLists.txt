cmap_library(cmap_common SOURCES status.cpp heap.cpp clock.cpp)
