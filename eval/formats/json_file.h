// Reading a whole JSON document from disk, for the formats that are JSON (scene graphs,
// 3RScan annotations, object reports).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "metrics/base/expected.h"

namespace rio10 {

// Reads a whole JSON file; errors name the path and, for syntax errors, the parser's position.
Expected<nlohmann::json> ReadJsonFile(const std::filesystem::path& path);

// The JSON text of `value`; never throws: invalid UTF-8 in a string (text a user sent) comes
// out as U+FFFD. Every answer and file that may hold such text is written through this.
std::string DumpJson(const nlohmann::json& value, int indent = -1);

}  // namespace rio10
