# Browser tests of the leaderboard pages: a real `rio10 serve` (pages from <build>/web, the
# default next to the executable) driven by headless Debian Chromium through playwright-core
# from web/node_modules.
find_program(RIO10_NODE node)
add_test(NAME browser/leaderboard_pages_test
         COMMAND ${RIO10_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/leaderboard_pages_test.mjs)
set_tests_properties(browser/leaderboard_pages_test PROPERTIES
  ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_BINARY_DIR=${PROJECT_BINARY_DIR};RIO10_EXE=$<TARGET_FILE:rio10>;RIO10_CHROMIUM=/usr/bin/chromium"
  LABELS browser TIMEOUT 300)

# The report page in headless Chromium (a fixture summary written by write_report_fixture).
add_executable(write_report_fixture ${CMAKE_CURRENT_SOURCE_DIR}/write_report_fixture.cc)
target_link_libraries(write_report_fixture PRIVATE rio10_scoring)
set_target_properties(write_report_fixture PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                      ${PROJECT_BINARY_DIR}/tests)
add_test(NAME browser/report_page_test
         COMMAND ${RIO10_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/report_page_test.mjs)
set_tests_properties(browser/report_page_test PROPERTIES
  ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_BINARY_DIR=${PROJECT_BINARY_DIR};RIO10_WRITE_REPORT_FIXTURE=$<TARGET_FILE:write_report_fixture>;RIO10_EXE=$<TARGET_FILE:rio10>;RIO10_CHROMIUM=/usr/bin/chromium"
  LABELS browser TIMEOUT 300)

# The pages' pure code under node (no browser): the change-correlation average over frames,
# fixed decimals per column, the leaderboard CSV.
add_test(NAME web/page_code_test
         COMMAND ${RIO10_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/page_code_test.mjs)
set_tests_properties(web/page_code_test PROPERTIES
  ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR}" LABELS web TIMEOUT 60)

# The report page of `rio10 compare` (three methods on a synthetic world) in headless Chromium.
add_test(NAME browser/compare_report_test
         COMMAND ${RIO10_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/compare_report_test.mjs)
set_tests_properties(browser/compare_report_test PROPERTIES
  ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_BINARY_DIR=${PROJECT_BINARY_DIR};RIO10_EXE=$<TARGET_FILE:rio10>;RIO10_CHROMIUM=/usr/bin/chromium"
  LABELS browser TIMEOUT 300)
