# rio10_library(NAME DEPS ... [TEST_DEPS ...]): one static library `rio10_NAME` from the *.cc
# files of the current folder (minus *_test.cc, *_main.cc and *_module.cc), and one test
# executable per *_test.cc, registered in CTest as `<folder>/<file>`
# (e.g. `eval/formats/pose_file_test`).
# DEPS are the only libraries the folder may use: a call into any other layer fails to link.
# Adding a file to a folder needs no CMake edit.
function(rio10_library name)
  cmake_parse_arguments(ARG "" "" "DEPS;TEST_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  list(FILTER sources EXCLUDE REGEX "_(test|main|module)\\.cc$")
  set(lib rio10_${name})
  if(sources)
    add_library(${lib} STATIC ${sources})
    target_include_directories(${lib} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${lib} PUBLIC ${ARG_DEPS})
    # Linked into shared objects too (the verb modules of server/cli, the Python module of
    # eval/python); executables stay PIE.
    set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    add_library(${lib} INTERFACE)
    target_include_directories(${lib} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${lib} INTERFACE ${ARG_DEPS})
  endif()
  if(NOT RIO10_BUILD_TESTS)
    return()
  endif()
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  foreach(test_source ${tests})
    get_filename_component(test_name ${test_source} NAME_WE)
    set(exe ${name}_${test_name})
    add_executable(${exe} ${test_source})
    target_link_libraries(${exe} PRIVATE ${lib} rio10_testing ${ARG_TEST_DEPS} GTest::gmock
                                         GTest::gtest_main)
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
    add_test(NAME ${folder}/${test_name} COMMAND ${exe})
    # XDG_CACHE_HOME: the depth checksums of the dataset fingerprint go to the build, not home.
    set_tests_properties(${folder}/${test_name} PROPERTIES
      ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_BINARY_DIR=${PROJECT_BINARY_DIR};XDG_CACHE_HOME=${PROJECT_BINARY_DIR}/test-cache"
      TIMEOUT 600)
  endforeach()
endfunction()
