# Browser tests of the leaderboard pages: a real `rio10 serve` (pages from <build>/web, the
# default next to the executable) driven by headless Debian Chromium through playwright-core
# from web/node_modules. The report page's test is registered with its code in eval/.
find_program(RIO10_NODE node)
add_test(NAME browser/leaderboard_pages_test
         COMMAND ${RIO10_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/leaderboard_pages_test.mjs)
set_tests_properties(browser/leaderboard_pages_test PROPERTIES
  ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_BINARY_DIR=${PROJECT_BINARY_DIR};RIO10_EXE=$<TARGET_FILE:rio10>;RIO10_CHROMIUM=/usr/bin/chromium"
  LABELS browser TIMEOUT 300)
