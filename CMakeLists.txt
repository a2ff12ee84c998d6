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
# A shared library is recorded (and loaded at start-up) only when something linked calls it,
# so a verb maps only what its code uses (docs/ARCHITECTURE.md, "What loads when").
add_link_options(-Wl,--as-needed)

option(RIO10_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RIO10_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" ON)
# `import rio10` (eval/python/, docs/PYTHON.md): a pybind11 module over the same libraries.
# Its shared object links the static libraries, so rio10_library builds them with -fPIC.
option(RIO10_BUILD_PYTHON "Build the Python module rio10 into build/python" ON)

# In-tree fuzz targets (tests/fuzz). OFF: each target is built with a replay driver and
# replays its corpus in CTest. ON (clang only): the whole project is compiled with libFuzzer
# coverage, AddressSanitizer and UndefinedBehaviorSanitizer, and each target links libFuzzer.
option(RIO10_FUZZ "Build the project with sanitizers and the fuzz targets with libFuzzer" OFF)
if(RIO10_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RIO10_FUZZ=ON needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure a new build folder with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(Dependencies)
include(Rio10Folder)
if(RIO10_BUILD_TESTS)
  enable_testing()
endif()

# Layers, lowest first: a folder links only the ones listed before it.
add_subdirectory(metrics)
add_subdirectory(render)
add_subdirectory(web)
add_subdirectory(eval)
add_subdirectory(submissions)
add_subdirectory(server)
if(RIO10_BUILD_PYTHON)
  add_subdirectory(eval/python)  # at the top like the executable: eval/* and validation
endif()
add_subdirectory(tests)
