# Datasets on disk, benchmark definition, pipelines and the CLI verbs.
set(RIO10_BENCHMARK_CC ${CMAKE_CURRENT_BINARY_DIR}/official_benchmark_data.cc)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/benchmark/metadata.json RIO10_METADATA_JSON)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/benchmark/intrinsics.txt RIO10_INTRINSICS_TXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/benchmark/official_benchmark_data.cc.in
               ${RIO10_BENCHMARK_CC} @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             benchmark/metadata.json benchmark/intrinsics.txt)
rio10_folder(eval DEPS rio10_render rio10_metrics ${OpenCV_LIBS} nlohmann_json::nlohmann_json
             TBB::tbb Qhull::qhull_r Qhull::qhullcpp PkgConfig::ZSTD CLI11::CLI11 Threads::Threads ZLIB::ZLIB PkgConfig::DEFLATE)
target_sources(rio10_eval PRIVATE ${RIO10_BENCHMARK_CC})
# The depth store (eval/depth_store_codec.cc): lz4 or zstd frames, XXH3 checksums.
target_link_libraries(rio10_eval PRIVATE PkgConfig::LZ4 PkgConfig::XXHASH)

# report.html (eval/report_html.cc): the page script and style are bundled from npm packages
# (web/src/<name>.entry.js -> <build>/web/<name>.js, .css and their CSP hashes, one command for
# all entries, target rio10_web_bundles) and embedded as string constants.
find_program(RIO10_NPM npm)
if(NOT RIO10_NPM)
  message(FATAL_ERROR "npm not found: the report page bundles npm packages (run scripts/setup.sh)")
endif()
set(RIO10_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(RIO10_WEB_OUT_DIR ${PROJECT_BINARY_DIR}/web CACHE INTERNAL "web bundles (npm run build)")
file(GLOB_RECURSE rio10_web_sources CONFIGURE_DEPENDS LIST_DIRECTORIES false ${RIO10_WEB_DIR}/src/*)
file(GLOB rio10_web_entries CONFIGURE_DEPENDS ${RIO10_WEB_DIR}/src/*.entry.js)
set(rio10_web_outputs "")
foreach(entry ${rio10_web_entries})
  get_filename_component(entry_name ${entry} NAME)
  string(REGEX REPLACE "\\.entry\\.js$" "" entry_name ${entry_name})
  foreach(ext js js.sha256 css css.sha256)
    list(APPEND rio10_web_outputs ${RIO10_WEB_OUT_DIR}/${entry_name}.${ext})
  endforeach()
endforeach()
# The leaderboard pages are copied next to the bundles (what `rio10 serve` serves by default).
file(GLOB rio10_web_pages CONFIGURE_DEPENDS ${RIO10_WEB_DIR}/src/pages/*.html)
foreach(page ${rio10_web_pages})
  get_filename_component(page_name ${page} NAME)
  list(APPEND rio10_web_outputs ${RIO10_WEB_OUT_DIR}/pages/${page_name})
endforeach()
add_custom_command(
  OUTPUT ${rio10_web_outputs}
  COMMAND ${CMAKE_COMMAND} -DWEB_DIR=${RIO10_WEB_DIR} -DOUT_DIR=${RIO10_WEB_OUT_DIR}
          -DNPM=${RIO10_NPM} -P ${PROJECT_SOURCE_DIR}/cmake/NpmBuild.cmake
  DEPENDS ${rio10_web_sources} ${RIO10_WEB_DIR}/build.mjs ${RIO10_WEB_DIR}/package.json
          ${RIO10_WEB_DIR}/package-lock.json ${PROJECT_SOURCE_DIR}/cmake/NpmBuild.cmake
  COMMENT "Bundling web/src/*.entry.js from npm packages (npm run build)"
  VERBATIM)
add_custom_target(rio10_web_bundles DEPENDS ${rio10_web_outputs})
# rio10_embed_web_bundle(TARGET ENTRY NAMESPACE): compiles web/src/ENTRY.entry.js's bundle into
# TARGET as NAMESPACE::kScript, kScriptHash, kStyle, kStyleHash (std::string_view chunks, with
# kScriptChunkCount... see cmake/EmbedFile.cmake; the hashes are CSP sources 'sha256-...').
# Usable from any folder added after this one (e.g. the leaderboard pages in server/).
function(rio10_embed_web_bundle target entry namespace)
  if(NOT EXISTS ${PROJECT_SOURCE_DIR}/web/src/${entry}.entry.js)
    message(FATAL_ERROR "rio10_embed_web_bundle: web/src/${entry}.entry.js does not exist")
  endif()
  set(dir ${RIO10_WEB_OUT_DIR})
  set(cc ${CMAKE_CURRENT_BINARY_DIR}/${entry}_page_assets.cc)
  add_custom_command(
    OUTPUT ${cc}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${cc} -DNAMESPACE=${namespace}
            "-DINPUTS=${dir}/${entry}.js|${dir}/${entry}.js.sha256|${dir}/${entry}.css|${dir}/${entry}.css.sha256"
            "-DSYMBOLS=kScript|kScriptHash|kStyle|kStyleHash"
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    DEPENDS ${dir}/${entry}.js ${dir}/${entry}.js.sha256 ${dir}/${entry}.css
            ${dir}/${entry}.css.sha256 ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    COMMENT "Embedding the ${entry} page bundle"
    VERBATIM)
  target_sources(${target} PRIVATE ${cc})
  add_dependencies(${target} rio10_web_bundles)
endfunction()
rio10_embed_web_bundle(rio10_eval report rio10::report_assets)
if(RIO10_BUILD_TESTS)
  # The report page in headless Chromium (Debian's, driven by playwright-core from web/).
  find_program(RIO10_NODE node)
  add_executable(write_report_fixture ${PROJECT_SOURCE_DIR}/tests/browser/write_report_fixture.cc)
  target_link_libraries(write_report_fixture PRIVATE rio10_eval)
  set_target_properties(write_report_fixture PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                        ${PROJECT_BINARY_DIR}/tests)
  add_test(NAME browser/report_page_test
           COMMAND ${RIO10_NODE} --test ${PROJECT_SOURCE_DIR}/tests/browser/report_page_test.mjs)
  set_tests_properties(browser/report_page_test PROPERTIES
    ENVIRONMENT "RIO10_SOURCE_DIR=${PROJECT_SOURCE_DIR};RIO10_BINARY_DIR=${PROJECT_BINARY_DIR};RIO10_WRITE_REPORT_FIXTURE=$<TARGET_FILE:write_report_fixture>;RIO10_CHROMIUM=/usr/bin/chromium"
    LABELS browser TIMEOUT 300)
endif()
