// Reading a whole JSON document from disk, for the formats that are JSON (scene graphs,
// 3RScan annotations, object reports).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "metrics/base/expected.h"

namespace rio10 {

// Reads a whole JSON file; errors name the path and, for syntax errors, the parser's position.
Expected<nlohmann::json> ReadJsonFile(const std::filesystem::path& path);

}  // namespace rio10
