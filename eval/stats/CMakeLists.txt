# The stats.txt pipeline: renders, change measures, VoL, context, pose novelty per frame; shards
# of it and their merge (stats_shards.cc: XXH3 fingerprints of the inputs).
rio10_library(stats DEPS rio10_dataset rio10_formats rio10_render rio10_metrics TBB::tbb
              Qhull::qhull_r opencv_imgproc TEST_DEPS rio10_synth)
target_link_libraries(rio10_stats PRIVATE PkgConfig::XXHASH)
# The AVX-512 walk must round as the SSE2 one: no contraction into fused multiply-adds.
set_source_files_properties(view_context_chains_avx512.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
