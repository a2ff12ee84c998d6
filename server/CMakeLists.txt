# HTTP API, accounts, leaderboard, workers.
rio10_library(server DEPS rio10_submissions rio10_scoring PkgConfig::HTTPLIB PkgConfig::SODIUM
              SQLite::SQLite3 TEST_DEPS rio10_dataset rio10_synth)
# The service's verbs and the executable's dispatch table (the top layer).
add_subdirectory(cli)
