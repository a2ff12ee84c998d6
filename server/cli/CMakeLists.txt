# The service's verbs (serve, worker, admin, submit, demo) and `rio10` itself: the dispatch
# table of every verb lives here, at the top, so no library includes upward.
rio10_library(server_cli DEPS rio10_server rio10_eval_cli rio10_submissions rio10_cli_grammar
              CLI11::CLI11)

# `rio10` holds the table (verb_table.inc) and `version`; every other verb lives in a module
# build/lib/rio10/librio10_MODULE_verbs.so that rio10 loads when the verb runs, so a verb maps
# only the shared libraries of its module (docs/ARCHITECTURE.md, "What loads when").
add_executable(rio10 rio10_main.cc)
target_link_libraries(rio10 PRIVATE rio10_server_cli)
set_target_properties(rio10 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS rio10 RUNTIME DESTINATION bin COMPONENT cli)

# rio10_verb_module(MODULE LIBRARIES...): MODULE_verbs_module.cc linked with LIBRARIES into a
# shared module that exports only rio10_verbs_v1 (verb_module.map): the static libraries inside
# stay local to it, so the module and the executable share no state. `ninja rio10` builds
# every module; installed next to the executable as ../lib/rio10/.
set(rio10_verb_module_map ${CMAKE_CURRENT_SOURCE_DIR}/verb_module.map)
function(rio10_verb_module module)
  set(target rio10_${module}_verbs)
  add_library(${target} MODULE ${module}_verbs_module.cc)
  target_link_libraries(${target} PRIVATE ${ARGN})
  target_link_options(${target} PRIVATE -Wl,--version-script=${rio10_verb_module_map}
                      -Wl,--exclude-libs,ALL)
  if(NOT RIO10_FUZZ)
    # Every symbol resolved at link time (the sanitizer runtimes live in the executable).
    target_link_options(${target} PRIVATE -Wl,--no-undefined)
  endif()
  set_target_properties(${target} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/rio10
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    LINK_DEPENDS ${rio10_verb_module_map})
  install(TARGETS ${target} LIBRARY DESTINATION lib/rio10 COMPONENT cli)
  add_dependencies(rio10 ${target})
endfunction()
rio10_verb_module(core rio10_eval_cli rio10_submissions)
rio10_verb_module(render rio10_eval_cli)
rio10_verb_module(baseline rio10_eval_cli)
rio10_verb_module(server rio10_server_cli)

if(RIO10_BUILD_TESTS)
  # verb_modules_test runs rio10 and its modules; it allows the core verbs to map OpenCV only
  # while the dataset's image reading links it.
  add_dependencies(server_cli_verb_modules_test rio10)
  get_target_property(rio10_dataset_links rio10_dataset LINK_LIBRARIES)
  set(rio10_dataset_links_opencv 0)
  if(rio10_dataset_links MATCHES "opencv_imgcodecs")
    set(rio10_dataset_links_opencv 1)
  endif()
  set_property(TEST server/cli/verb_modules_test APPEND PROPERTY ENVIRONMENT
               "RIO10_DATASET_LINKS_OPENCV=${rio10_dataset_links_opencv}")
endif()
