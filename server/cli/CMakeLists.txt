# The service's verbs (serve, worker, admin, submit, demo) and `rio10` itself: the dispatch
# table of every verb lives here, at the top, so no library includes upward.
rio10_library(server_cli DEPS rio10_server rio10_eval_cli rio10_submissions rio10_cli_grammar
              CLI11::CLI11)
add_executable(rio10 rio10_main.cc)
target_link_libraries(rio10 PRIVATE rio10_server_cli)
set_target_properties(rio10 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
