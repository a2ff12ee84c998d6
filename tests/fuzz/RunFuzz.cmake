# A bounded libFuzzer run for CTest (fuzz/NAME_run): copies CORPUS to WORK/corpus (the checked-in
# seeds stay untouched), fuzzes for SECONDS seconds with a 2 GB RSS limit and fails on a finding
# (its reproducer is WORK/crash-*, leak-*, oom-* or timeout-*).
#   cmake -DFUZZER=exe -DCORPUS=dir -DWORK=dir -DSECONDS=60 -P RunFuzz.cmake
foreach(var FUZZER CORPUS WORK SECONDS)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "RunFuzz.cmake: -D${var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/corpus)
file(COPY ${CORPUS}/ DESTINATION ${WORK}/corpus)
execute_process(
  COMMAND ${FUZZER} -max_total_time=${SECONDS} -rss_limit_mb=2048 -timeout=30
          -print_final_stats=1 -artifact_prefix=${WORK}/ ${WORK}/corpus
  RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "${FUZZER}: finding (exit ${result}); reproducer in ${WORK}/")
endif()
