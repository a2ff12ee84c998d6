# The benchmark definition (split, intrinsics), the dataset tree on disk, ground truth of a
# split, depth maps from PNG files or the depth store.
set(RIO10_BENCHMARK_CC ${CMAKE_CURRENT_BINARY_DIR}/official_benchmark_data.cc)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/benchmark_data/metadata.json RIO10_METADATA_JSON)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/benchmark_data/intrinsics.txt RIO10_INTRINSICS_TXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/benchmark_data/official_benchmark_data.cc.in
               ${RIO10_BENCHMARK_CC} @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             benchmark_data/metadata.json benchmark_data/intrinsics.txt)
rio10_library(dataset DEPS rio10_formats rio10_metrics nlohmann_json::nlohmann_json TBB::tbb
              PkgConfig::ZSTD)
target_sources(rio10_dataset PRIVATE ${RIO10_BENCHMARK_CC})
# The depth store (depth_store_codec.cc): lz4 or zstd frames, XXH3 checksums.
target_link_libraries(rio10_dataset PRIVATE PkgConfig::LZ4 PkgConfig::XXHASH)
