#include "eval/formats/json_file.h"

#include "metrics/base/file_io.h"

namespace rio10 {

Expected<nlohmann::json> ReadJsonFile(const std::filesystem::path& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  try {
    return nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {  // syntax, and numbers such as 1e400
    return Error{path.string() + ": not valid JSON: " + e.what()};
  }
}

std::string DumpJson(const nlohmann::json& value, int indent) {
  return value.dump(indent, ' ', /*ensure_ascii=*/false, nlohmann::json::error_handler_t::replace);
}

}  // namespace rio10
