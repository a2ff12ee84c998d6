# One Google Benchmark program per *_bench.cc; run them by hand, figures go to docs/PERFORMANCE.md.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(bench_source ${bench_sources})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE rio10_server_cli
                                              rio10_testing benchmark::benchmark)
  set_target_properties(${bench_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
# The image-decoding benchmark compares against OpenImageIO's texture read too.
target_link_libraries(image_decode_bench PRIVATE PkgConfig::OIIO)
# The backend benchmark and server_bench --only scoring start a PostgreSQL cluster of their own.
target_link_libraries(backend_bench PRIVATE rio10_testing_postgres)
target_link_libraries(server_bench PRIVATE rio10_testing_postgres)
