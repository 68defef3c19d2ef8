# DDS for CMAP peers: the IDL types (generated here at build time, never
# committed) and the transport. Generated types stay inside peers/: they are
# linked PRIVATE into cmap_dds, whose public headers mention none of them.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(CMAP_IDL_DIR ${PROJECT_SOURCE_DIR}/idl)
set(CMAP_IDL_NAMES Geometry Consensus Mapping)
set(CMAP_IDL_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(idl_files "")
set(idl_outputs "")
foreach(name IN LISTS CMAP_IDL_NAMES)
  list(APPEND idl_files ${CMAP_IDL_DIR}/${name}.idl)
  list(APPEND idl_outputs ${CMAP_IDL_GEN_DIR}/${name}.h ${CMAP_IDL_GEN_DIR}/${name}.cxx
              ${CMAP_IDL_GEN_DIR}/${name}PubSubTypes.h ${CMAP_IDL_GEN_DIR}/${name}PubSubTypes.cxx)
endforeach()
# -replace: without it fastddsgen silently keeps stale files. The output
# directory must exist before fastddsgen runs.
add_custom_command(
  OUTPUT ${idl_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAP_IDL_GEN_DIR}
  COMMAND ${FASTDDSGEN} -cs -replace -d ${CMAP_IDL_GEN_DIR} -I ${CMAP_IDL_DIR} ${idl_files}
  DEPENDS ${idl_files}
  COMMENT "fastddsgen: ${CMAP_IDL_NAMES}"
  VERBATIM)

# Generated code: compiled without the project's warnings, included as SYSTEM.
add_library(cmap_dds_idl STATIC ${idl_outputs})
target_include_directories(cmap_dds_idl SYSTEM PUBLIC ${CMAP_IDL_GEN_DIR})
target_link_libraries(cmap_dds_idl PUBLIC fastrtps fastcdr)

cmap_library(cmap_dds
  SOURCES
    conversions.cpp
    dds_options.cpp
    dds_transport.cpp
    live_set.cpp
    neighbour_caps.cpp
    qos.cpp
    rejection_log.cpp
    samples.cpp
    security.cpp
  DEPS cmap_graph cmap_matching cmap_map cmap_consensus cmap_outliers cmap_security
  PRIVATE_DEPS cmap_dds_idl spdlog::spdlog fmt::fmt)
