cmake_minimum_required(VERSION 3.25)
# C is enabled because PCL's VTK dependency probes with the C compiler.
project(cmap VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(CMAP_BUILD_TESTS "Build the unit and integration tests" ON)
# benchmarks/: PCL-free translation units (matching's public headers are),
# so they cost little to build and stay on by default.
option(CMAP_BUILD_BENCHMARKS "Build the Google Benchmark targets in benchmarks/" ON)

# Never -march=native: Debian's PCL and Ceres are built for generic x86-64 and
# a mismatched Eigen alignment crashes at run time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL 3 REQUIRED)
# ROS 1 bags for `cmap import rosbag`: optional for CMake (without it the command says what
# is missing), always present where scripts/deps.sh ran.
include(cmake/CmapRos1.cmake)

# Warnings apply to project code only; third-party headers come in as SYSTEM.
add_library(cmap_warnings INTERFACE)
target_compile_options(cmap_warnings INTERFACE -Wall -Wextra -Wpedantic)

include(cmake/CmapHelpers.cmake)

add_subdirectory(src)
add_subdirectory(consensus)
add_subdirectory(peers)
if(CMAP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(CMAP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
