# Parsing and validating uploaded pose files, storage, the scoring job queue.
rio10_library(submissions DEPS rio10_dataset rio10_formats nlohmann_json::nlohmann_json
              SQLite::SQLite3 PkgConfig::SODIUM CLI11::CLI11)
