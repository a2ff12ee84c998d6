// Scene graphs: the input is split at the first NUL byte into objects.json and
// relationships.json, each parsed without exceptions (an unparsable document is skipped), then
// ParseSceneGraphs; a parsed result is written back to JSON.
#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "eval/formats/scene_graph_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = rio10::fuzz::SplitInput(rio10::fuzz::AsText(data, size), '\0', 2);
  if (parts.size() != 2) return 0;
  const auto objects = nlohmann::json::parse(parts[0], nullptr, /*allow_exceptions=*/false);
  const auto relationships = nlohmann::json::parse(parts[1], nullptr, /*allow_exceptions=*/false);
  if (objects.is_discarded() || relationships.is_discarded()) return 0;
  const auto graphs =
      rio10::ParseSceneGraphs(objects, "objects.json", relationships, "relationships.json");
  if (graphs.ok()) {
    (void)rio10::ObjectsJson(*graphs).dump();
    (void)rio10::RelationshipsJson(*graphs).dump();
  }
  return 0;
}
