# HTTP API, accounts, leaderboard, workers.
rio10_library(server DEPS rio10_submissions rio10_scoring PkgConfig::HTTPLIB PkgConfig::SODIUM
              SQLite::SQLite3 TEST_DEPS rio10_dataset rio10_testing_postgres rio10_synth)
# The service's verbs and the executable's dispatch table (the top layer).
add_subdirectory(cli)
if(RIO10_BUILD_TESTS)
  # Two serve and four worker processes on one PostgreSQL database, with kills and a restart
  # of the database (about a minute).
  set_tests_properties(server/shared_database_test PROPERTIES LABELS "slow;postgres")
  # Runs `rio10 worker` processes.
  add_dependencies(server_verb_worker_test rio10)
endif()
