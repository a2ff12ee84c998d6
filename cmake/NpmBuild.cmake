# Builds the web bundles (cmake -P script, run at build time by eval/CMakeLists.txt):
#   cmake -DWEB_DIR=<repo>/web -DOUT_DIR=<build>/web -DNPM=/usr/bin/npm -P NpmBuild.cmake
# Installs web/node_modules with `npm ci` first when it is missing or older than
# package-lock.json (same stamp as scripts/setup.sh), then runs `npm run build -- --outdir`.
# Each build folder gets its own OUT_DIR, so parallel build folders never share outputs.
cmake_minimum_required(VERSION 3.25)

foreach(var WEB_DIR OUT_DIR NPM)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "NpmBuild.cmake: -D${var}=... is required")
  endif()
endforeach()

set(lock_file "${WEB_DIR}/package-lock.json")
set(stamp "${WEB_DIR}/node_modules/.rio10-lock-stamp")
# Build folders share web/node_modules: serialize the install check across processes.
string(SHA256 web_dir_hash "${WEB_DIR}")
string(SUBSTRING "${web_dir_hash}" 0 16 web_dir_hash)
set(mutex "/tmp/rio10-npm-${web_dir_hash}.lock")
file(LOCK "${mutex}" GUARD PROCESS TIMEOUT 900 RESULT_VARIABLE lock_result)
if(NOT lock_result EQUAL 0)
  message(FATAL_ERROR "NpmBuild.cmake: could not lock ${mutex}: ${lock_result}")
endif()
set(install_needed TRUE)
if(EXISTS "${stamp}")
  execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${stamp}" "${lock_file}"
                  RESULT_VARIABLE differs)
  if(differs EQUAL 0)
    set(install_needed FALSE)
  endif()
endif()
if(install_needed)
  message(STATUS "web/node_modules is missing or stale: running npm ci in ${WEB_DIR}")
  execute_process(COMMAND "${NPM}" ci --no-audit --no-fund --loglevel=error
                  WORKING_DIRECTORY "${WEB_DIR}" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "`npm ci` failed in ${WEB_DIR} (exit ${rc}). The report page bundles "
                        "npm packages: make the npm registry reachable or run scripts/setup.sh.")
  endif()
  file(COPY_FILE "${lock_file}" "${stamp}")
endif()
file(LOCK "${mutex}" RELEASE)

execute_process(COMMAND "${NPM}" run --silent build -- --outdir "${OUT_DIR}"
                WORKING_DIRECTORY "${WEB_DIR}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "`npm run build` failed in ${WEB_DIR} (exit ${rc})")
endif()
