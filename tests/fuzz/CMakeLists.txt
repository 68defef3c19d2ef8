# Fuzz targets (issue 18; tests/fuzz/README.md). Each <name>_fuzz.cpp defines
# LLVMFuzzerTestOneInput. In the normal build it is linked with corpus_driver.cpp and ctest
# (label fuzz) replays corpus/<name> and regressions/<name> through it; scripts/fuzz.sh
# configures build-fuzz with clang and CMAP_LIBFUZZER=ON, which links libFuzzer instead.
option(CMAP_LIBFUZZER "Link the fuzz targets with libFuzzer (clang; scripts/fuzz.sh)" OFF)

# cmap_fuzz(NAME DEPS ... [SOURCES ...] [CORPUS ...]): the target NAME_fuzz from NAME_fuzz.cpp;
# CORPUS names more seed folders of the checkout (its configs) that ctest replays too.
function(cmap_fuzz name)
  cmake_parse_arguments(ARG "" "" "DEPS;SOURCES;CORPUS" ${ARGN})
  set(target ${name}_fuzz)
  add_executable(${target} ${target}.cpp ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} cmap_warnings)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  if(CMAP_LIBFUZZER)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    return()
  endif()
  target_sources(${target} PRIVATE corpus_driver.cpp)
  set(dir ${CMAKE_CURRENT_SOURCE_DIR})
  list(TRANSFORM ARG_CORPUS PREPEND ${PROJECT_SOURCE_DIR}/)
  add_test(NAME fuzz.${name} COMMAND ${target} ${dir}/corpus/${name} ${dir}/regressions/${name} ${ARG_CORPUS})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 60)
endfunction()

cmap_fuzz(g2o DEPS cmap_io)
cmap_fuzz(tum DEPS cmap_io)
cmap_fuzz(kitti_poses DEPS cmap_dataset SOURCES ${PROJECT_SOURCE_DIR}/src/importers/kitti_sequence.cpp)
cmap_fuzz(pcd DEPS cmap_dataset)
cmap_fuzz(dataset_yaml DEPS cmap_dataset)
cmap_fuzz(detections DEPS cmap_dataset)
cmap_fuzz(state DEPS cmap_io nlohmann_json::nlohmann_json SOURCES ${PROJECT_SOURCE_DIR}/peers/peer/peer_state.cpp)
cmap_fuzz(swarm_scenario DEPS cmap_dataset yaml-cpp SOURCES ${PROJECT_SOURCE_DIR}/peers/swarm/scenario.cpp
          CORPUS configs/scenarios)
cmap_fuzz(sim_scenario DEPS cmap_simulation CORPUS configs/scenarios)
cmap_fuzz(peer_config DEPS cmap_peer CORPUS configs/peers)
cmap_fuzz(dds_samples DEPS cmap_dds cmap_dds_idl)
