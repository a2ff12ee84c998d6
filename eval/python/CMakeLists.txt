# `import rio10` (docs/PYTHON.md): the pybind11 extension rio10._core over the libraries of the
# CLI, and the pure-Python package rio10/ (API, figures), both laid out in build/python/rio10 so
# that PYTHONPATH=build/python imports it; `cmake --install build --component python` installs
# the same folder into RIO10_PYTHON_INSTALL_DIR.
set(rio10_python_dir ${PROJECT_BINARY_DIR}/python/rio10)
file(GLOB rio10_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
pybind11_add_module(rio10_python MODULE ${rio10_python_sources})
target_include_directories(rio10_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rio10_python PRIVATE rio10_scoring rio10_submissions rio10_dataset
                      rio10_formats rio10_render rio10_metrics TBB::tbb nlohmann_json::nlohmann_json)
set_target_properties(rio10_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${rio10_python_dir})

file(GLOB rio10_python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rio10/*.py)
set(rio10_python_copies "")
foreach(source ${rio10_python_files})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${rio10_python_dir}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${rio10_python_dir}/${name}
                     DEPENDS ${source} VERBATIM)
  list(APPEND rio10_python_copies ${rio10_python_dir}/${name})
endforeach()
add_custom_target(rio10_python_package ALL DEPENDS ${rio10_python_copies})
add_dependencies(rio10_python rio10_python_package)

set(RIO10_PYTHON_INSTALL_DIR
    "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE PATH "where `cmake --install build --component python` puts rio10/ (relative: under the prefix)")
install(TARGETS rio10_python LIBRARY DESTINATION ${RIO10_PYTHON_INSTALL_DIR}/rio10 COMPONENT python)
install(FILES ${rio10_python_files} DESTINATION ${RIO10_PYTHON_INSTALL_DIR}/rio10 COMPONENT python)

if(RIO10_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy, matplotlib, pytest"
                  RESULT_VARIABLE rio10_python_test_modules OUTPUT_QUIET ERROR_QUIET)
  if(NOT rio10_python_test_modules EQUAL 0)
    message(FATAL_ERROR "${Python_EXECUTABLE} lacks numpy, matplotlib or pytest: install "
                        "python3-numpy python3-matplotlib python3-pytest (scripts/setup.sh)")
  endif()
  # The pytest suites of eval/python/tests, against the CLI on the same inputs.
  add_test(NAME eval/python/pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(eval/python/pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;RIO10_EXE=$<TARGET_FILE:rio10>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 600)
endif()
