# One folder per concern; data flows sensor -> matching -> graph -> mapping.
add_subdirectory(common)
add_subdirectory(geometry)
add_subdirectory(graph)
add_subdirectory(io)
add_subdirectory(matching)
add_subdirectory(mapping)
add_subdirectory(evaluation)
add_subdirectory(simulation)
