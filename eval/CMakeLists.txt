# Datasets on disk, benchmark definition, pipelines and the CLI verbs.
set(RIO10_BENCHMARK_CC ${CMAKE_CURRENT_BINARY_DIR}/official_benchmark_data.cc)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/benchmark/metadata.json RIO10_METADATA_JSON)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/benchmark/intrinsics.txt RIO10_INTRINSICS_TXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/benchmark/official_benchmark_data.cc.in
               ${RIO10_BENCHMARK_CC} @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             benchmark/metadata.json benchmark/intrinsics.txt)
rio10_folder(eval DEPS rio10_render rio10_metrics ${OpenCV_LIBS} nlohmann_json::nlohmann_json
             TBB::tbb Qhull::qhull_r Qhull::qhullcpp PkgConfig::ZSTD CLI11::CLI11 Threads::Threads)
target_sources(rio10_eval PRIVATE ${RIO10_BENCHMARK_CC})
