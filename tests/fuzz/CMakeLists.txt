# Fuzz targets, one per parser: NAME_fuzz.cc defines LLVMFuzzerTestOneInput over the public API.
#   normal build:   NAME_fuzz = target + replay_main.cc; CTest fuzz/NAME_replay replays
#                   corpus/NAME/ and crashes/NAME/ (when it holds inputs).
#   RIO10_FUZZ=ON:  NAME_fuzz = target + libFuzzer; fuzz/NAME_replay runs the same inputs once
#                   (-runs=0) and fuzz/NAME_run (label slow) fuzzes a copy of the corpus for
#                   RIO10_FUZZ_SECONDS seconds (RunFuzz.cmake).
# known/NAME/ holds reproducers of findings that are not fixed yet: never replayed here.
add_library(rio10_fuzz_support STATIC fuzz_support.cc)
target_include_directories(rio10_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
if(NOT RIO10_FUZZ)
  add_library(rio10_fuzz_replay OBJECT replay_main.cc)
endif()

# `ninja fuzz_targets` builds every target (and only what they link).
add_custom_target(fuzz_targets)

set(RIO10_FUZZ_SECONDS 60 CACHE STRING "Length of each fuzz/NAME_run test (RIO10_FUZZ=ON)")

function(rio10_fuzz_target name)
  set(exe ${name}_fuzz)
  if(RIO10_FUZZ)
    add_executable(${exe} ${exe}.cc)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${exe} ${exe}.cc $<TARGET_OBJECTS:rio10_fuzz_replay>)
  endif()
  target_link_libraries(${exe} PRIVATE rio10_fuzz_support ${ARGN})
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/fuzz)
  add_dependencies(fuzz_targets ${exe})

  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(folders ${corpus})
  file(GLOB crashes CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name}/*)
  if(crashes)
    list(APPEND folders ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name})
  endif()
  if(RIO10_FUZZ)
    add_test(NAME fuzz/${name}_replay COMMAND ${exe} -runs=0 -rss_limit_mb=2048 ${folders})
    add_test(NAME fuzz/${name}_run
             COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${exe}> -DCORPUS=${corpus}
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${name} -DSECONDS=${RIO10_FUZZ_SECONDS}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/RunFuzz.cmake)
    math(EXPR run_timeout "${RIO10_FUZZ_SECONDS} + 300")
    set_tests_properties(fuzz/${name}_run PROPERTIES LABELS "fuzz;slow" TIMEOUT ${run_timeout})
  else()
    add_test(NAME fuzz/${name}_replay COMMAND ${exe} ${folders})
  endif()
  set_tests_properties(fuzz/${name}_replay PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

rio10_fuzz_target(pose_file rio10_submissions)
rio10_fuzz_target(upload rio10_submissions)
rio10_fuzz_target(errors_file rio10_formats)
rio10_fuzz_target(stats_table rio10_formats)
rio10_fuzz_target(scene_graph rio10_formats)
rio10_fuzz_target(object_annotations rio10_formats)
rio10_fuzz_target(object_predictions rio10_formats)
rio10_fuzz_target(json_file rio10_formats)
rio10_fuzz_target(intrinsics rio10_dataset)
rio10_fuzz_target(pose_matrix rio10_dataset)
rio10_fuzz_target(depth_store rio10_dataset)
rio10_fuzz_target(images rio10_dataset)
rio10_fuzz_target(image_decode rio10_base)
rio10_fuzz_target(obj_mesh rio10_render)
rio10_fuzz_target(ply_mesh rio10_render)
# The whole server from memory: the route table on httplib's parser (memory_server.h).
add_library(rio10_fuzz_server STATIC memory_server.cc)
target_link_libraries(rio10_fuzz_server PUBLIC rio10_fuzz_support rio10_server rio10_testing)
rio10_fuzz_target(server_request rio10_fuzz_server)
