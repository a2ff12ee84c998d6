# Camera re-localization scoring (rio10 eval), object and retrieval scoring, the report pages.
rio10_library(scoring DEPS rio10_dataset rio10_formats rio10_render rio10_metrics TBB::tbb
              nlohmann_json::nlohmann_json TEST_DEPS rio10_synth)
rio10_embed_web_bundle(rio10_scoring report rio10::report_assets)
