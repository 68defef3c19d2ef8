add_subdirectory(cmap)
add_subdirectory(dds)
add_subdirectory(peer)
add_subdirectory(swarm)
