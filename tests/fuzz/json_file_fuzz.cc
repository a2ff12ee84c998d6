// ReadJsonFile, the reader of every JSON input of `rio10 retrieval` and `rio10 objects`
// (objects.json, relationships.json, 3RScan.json): a bad document must come back as an error.
#include <cstddef>
#include <cstdint>

#include "eval/formats/json_file.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = rio10::fuzz::WriteScratchFile("objects.json", rio10::fuzz::AsText(data, size));
  const auto document = rio10::ReadJsonFile(path);
  (void)document;
  return 0;
}
