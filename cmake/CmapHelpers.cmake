# cmap_library(NAME SOURCES ... DEPS ...): a static library of project code with the
# project's warnings; include roots are the tree's top and src/.
function(cmap_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE cmap_warnings ${ARG_PRIVATE_DEPS})
endfunction()

# cmap_test(NAME SOURCE DEPS ...): one GoogleTest executable, registered with CTest.
# Tests run from the source tree so they can reach ../shared/data by a stable path
# (testing::SourceDir() is the working directory). One environment variable only:
# gtest_discover_tests (CMake 3.25) splits a list value into separate properties.
# SERIAL: the test's cases run alone (multi-process runs whose timing the
# rest of the suite would disturb). LABELS: ctest labels (ctest -L NAME).
function(cmap_test name source)
  cmake_parse_arguments(ARG "SERIAL" "" "DEPS;LABELS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} cmap_test_support GTest::gtest GTest::gmock GTest::gtest_main cmap_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  set(extra "")
  if(ARG_LABELS)
    list(APPEND extra LABELS ${ARG_LABELS})
  endif()
  if(ARG_SERIAL)
    list(APPEND extra RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "CMAP_BINARY_DIR=${PROJECT_BINARY_DIR}" ${extra})
endfunction()
