#include "eval/formats/json_file.h"

#include "metrics/base/file_io.h"

namespace rio10 {

Expected<nlohmann::json> ReadJsonFile(const std::filesystem::path& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  try {
    return nlohmann::json::parse(*text);
  } catch (const nlohmann::json::parse_error& e) {
    return Error{path.string() + ": not valid JSON: " + e.what()};
  }
}

}  // namespace rio10
