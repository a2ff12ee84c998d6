# Shared test helpers (temporary folders, fixture writers) and the benchmarks.
add_library(rio10_testing STATIC testing/temp_dir.cc testing/fixture_files.cc)
target_include_directories(rio10_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rio10_testing PUBLIC rio10_eval GTest::gtest)
if(RIO10_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
