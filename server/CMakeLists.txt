# HTTP API, accounts, leaderboard, workers.
rio10_folder(server DEPS rio10_submissions PkgConfig::HTTPLIB PkgConfig::SODIUM SQLite::SQLite3)
