# Shared helpers for tests: paths to the source tree and ../shared/data.
add_library(cmap_test_support INTERFACE)
target_include_directories(cmap_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cmap_test_support INTERFACE GTest::gtest)

add_subdirectory(geometry)
add_subdirectory(graph)
add_subdirectory(io)
add_subdirectory(matching)
add_subdirectory(mapping)
add_subdirectory(evaluation)
add_subdirectory(simulation)
add_subdirectory(consensus)
add_subdirectory(peers)
