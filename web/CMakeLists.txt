# The pages' scripts and styles (report.html, eval/scoring/report_html.cc, and the leaderboard's),
# bundled from npm packages: web/src/<name>.entry.js -> <build>/web/<name>.js, .css and their
# CSP hashes, one command for all entries, target rio10_web_bundles; embedded as string
# constants by rio10_embed_web_bundle.
set(RIO10_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(RIO10_WEB_OUT_DIR ${PROJECT_BINARY_DIR}/web CACHE INTERNAL "web bundles (npm run build)")
# Without npm only these targets fail (at build time), so the layers below build alone.
find_program(RIO10_NPM npm)
if(RIO10_NPM)
  set(rio10_npm_build ${CMAKE_COMMAND} -DWEB_DIR=${RIO10_WEB_DIR} -DOUT_DIR=${RIO10_WEB_OUT_DIR}
                      -DNPM=${RIO10_NPM} -P ${PROJECT_SOURCE_DIR}/cmake/NpmBuild.cmake)
else()
  set(rio10_npm_build ${CMAKE_COMMAND} -E echo
      "npm not found: the web pages bundle npm packages (run scripts/setup.sh)"
      COMMAND ${CMAKE_COMMAND} -E false)
endif()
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
  COMMAND ${rio10_npm_build}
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
