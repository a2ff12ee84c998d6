// 3RScan.json object annotations: JSON parsed without exceptions (an unparsable document is
// skipped), then ParseObjectAnnotations; a parsed result is written back to JSON.
#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "eval/formats/object_annotations_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto document =
      nlohmann::json::parse(rio10::fuzz::AsText(data, size), nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded()) return 0;
  const auto annotations = rio10::ParseObjectAnnotations(document, "3RScan.json");
  if (annotations.ok()) {
    (void)rio10::ObjectAnnotationsJson(*annotations).dump();
    (void)annotations->ReferenceOfRescan();
  }
  return 0;
}
