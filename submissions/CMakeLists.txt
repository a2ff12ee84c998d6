# Parsing and validating uploaded pose files, storage, the scoring job queue.
rio10_folder(submissions DEPS rio10_eval ZLIB::ZLIB nlohmann_json::nlohmann_json SQLite::SQLite3 PkgConfig::SODIUM)
