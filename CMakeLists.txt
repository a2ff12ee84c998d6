cmake_minimum_required(VERSION 3.25)
project(rio10 VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra -Werror)

option(RIO10_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RIO10_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(Dependencies)
include(Rio10Folder)
if(RIO10_BUILD_TESTS)
  enable_testing()
endif()

# Layers, lowest first: a folder links only the ones listed before it.
add_subdirectory(metrics)
add_subdirectory(render)
add_subdirectory(eval)
add_subdirectory(submissions)
add_subdirectory(server)
add_subdirectory(tests)

add_executable(rio10 eval/rio10_main.cc)
target_link_libraries(rio10 PRIVATE rio10_server rio10_submissions rio10_eval)
set_target_properties(rio10 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
