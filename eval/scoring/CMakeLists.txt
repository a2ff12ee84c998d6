# Camera re-localization scoring (rio10 eval), object and retrieval scoring, the report pages.
rio10_library(scoring DEPS rio10_dataset rio10_formats rio10_render rio10_metrics TBB::tbb
              nlohmann_json::nlohmann_json TEST_DEPS rio10_synth)
rio10_embed_web_bundle(rio10_scoring report rio10::report_assets)
# The default label -> category table of `rio10 objects`, compiled in from its text file.
set(rio10_categories_cc ${CMAKE_CURRENT_BINARY_DIR}/object_categories_data.cc)
add_custom_command(
  OUTPUT ${rio10_categories_cc}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${rio10_categories_cc} -DNAMESPACE=rio10::category_assets
          -DINPUTS=${CMAKE_CURRENT_SOURCE_DIR}/object_categories.txt -DSYMBOLS=kCategories
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/object_categories.txt ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
  COMMENT "Embedding eval/scoring/object_categories.txt"
  VERBATIM)
target_sources(rio10_scoring PRIVATE ${rio10_categories_cc})
