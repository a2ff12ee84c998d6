# Shared test helpers (temporary folders, fixture writers) and the benchmarks.
add_library(rio10_testing STATIC testing/temp_dir.cc testing/fixture_files.cc)
target_include_directories(rio10_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rio10_testing PUBLIC rio10_base opencv_core opencv_imgcodecs GTest::gtest)
# A PostgreSQL cluster per test executable, for the tests that run on both database backends.
add_library(rio10_testing_postgres STATIC testing/postgres_cluster.cc)
target_include_directories(rio10_testing_postgres PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rio10_testing_postgres PUBLIC PkgConfig::LIBPQ)
if(RIO10_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(RIO10_BUILD_TESTS)
  add_subdirectory(fuzz)
  add_subdirectory(browser)
  # `rio10 demo` end to end (world, baselines, stats, reports in headless Chromium, retrieval,
  # objects, the leaderboard with the baselines, a rerun that reuses everything).
  add_test(NAME e2e/demo_test COMMAND ${RIO10_NODE} --test ${PROJECT_SOURCE_DIR}/tests/e2e/demo_test.mjs)
  set_tests_properties(e2e/demo_test PROPERTIES
    ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_EXE=$<TARGET_FILE:rio10>;RIO10_CHROMIUM=/usr/bin/chromium"
    LABELS "e2e;browser" TIMEOUT 900)
  # The same flow with `rio10 demo --db postgresql://...` on a PostgreSQL cluster the test
  # starts (tests/e2e/postgres_cluster.mjs); reported as skipped only without the binaries.
  add_test(NAME e2e/demo_postgres_test COMMAND ${RIO10_NODE} --test ${PROJECT_SOURCE_DIR}/tests/e2e/demo_test.mjs)
  set_tests_properties(e2e/demo_postgres_test PROPERTIES
    ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_EXE=$<TARGET_FILE:rio10>;RIO10_CHROMIUM=/usr/bin/chromium;RIO10_E2E_DB=postgres"
    SKIP_REGULAR_EXPRESSION "PostgreSQL server binaries not found"
    LABELS "e2e;browser;postgres" TIMEOUT 900)
  # No text points to a document the repository does not contain (docs/METRICS.md instead).
  add_test(NAME docs/self_contained_test
           COMMAND ${RIO10_NODE} --test ${PROJECT_SOURCE_DIR}/tests/docs/self_contained_test.mjs)
  set_tests_properties(docs/self_contained_test PROPERTIES
    ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 60)
  # The cluster examples of scripts/cluster/ (docs/CLUSTER.md) without a cluster: the Slurm
  # scripts per array task and the Kubernetes manifests' commands per completion index, on a
  # synthetic world, merged and compared with one run (Python 3 with PyYAML).
  find_program(RIO10_PYTHON3 python3 REQUIRED)
  add_test(NAME cluster/scripts_test
           COMMAND ${RIO10_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/cluster/cluster_scripts_test.py)
  set_tests_properties(cluster/scripts_test PROPERTIES
    ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_EXE=$<TARGET_FILE:rio10>" TIMEOUT 300)
  # The production setup: `rio10 serve` behind Debian's nginx with server/deploy/nginx/rio10.conf,
  # under slow-header, header-flood, per-address and slow-body attacks (docs/SECURITY.md).
  add_test(NAME e2e/nginx_proxy_test COMMAND ${RIO10_NODE} --test ${PROJECT_SOURCE_DIR}/tests/e2e/nginx_proxy_test.mjs)
  set_tests_properties(e2e/nginx_proxy_test PROPERTIES
    ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_EXE=$<TARGET_FILE:rio10>;RIO10_NGINX=/usr/sbin/nginx"
    LABELS e2e TIMEOUT 300)
endif()
