# The synthetic RIO10-format world (`rio10 synth`, the embedded default of the demo).
rio10_library(synth DEPS rio10_dataset rio10_formats rio10_render rio10_metrics TBB::tbb
              opencv_imgproc nlohmann_json::nlohmann_json TEST_DEPS rio10_scoring rio10_stats
              PkgConfig::OIIO)
