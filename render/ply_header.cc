#include "render/ply_header.h"

#include <algorithm>
#include <sstream>
#include <utility>

namespace rio10 {
namespace {

// "format ascii 1.0" or "format binary_little_endian 1.0".
Status ParseFormatLine(std::istringstream& words, const std::string& where, PlyHeader& header) {
  std::string format, version;
  words >> format >> version;
  if (format == "ascii") {
    header.binary = false;
  } else if (format == "binary_little_endian") {
    header.binary = true;
  } else {
    return Error{where + "unsupported format '" + format +
                 "' (ascii and binary_little_endian are read)"};
  }
  return OkStatus();
}

Status ParseElementLine(std::istringstream& words, std::string_view line, const std::string& where,
                        PlyHeader& header) {
  PlyElement element;
  long long count = -1;
  words >> element.name >> count;
  if (element.name.empty() || count < 0 || words.fail()) {
    return Error{where + "malformed element line '" + std::string(line) + "'"};
  }
  element.count = static_cast<std::size_t>(count);
  header.elements.push_back(std::move(element));
  return OkStatus();
}

// "property TYPE NAME" or "property list COUNT_TYPE ITEM_TYPE NAME", into the last element.
Status ParsePropertyLine(std::istringstream& words, std::string_view line, const std::string& where,
                         PlyHeader& header) {
  if (header.elements.empty()) return Error{where + "property before any element"};
  PlyProperty property;
  std::string type;
  words >> type;
  if (type == "list") {
    std::string count_type, item_type;
    words >> count_type >> item_type >> property.name;
    auto ct = ParsePlyType(count_type);
    auto it = ParsePlyType(item_type);
    if (!ct || !it || property.name.empty()) {
      return Error{where + "malformed list property '" + std::string(line) + "'"};
    }
    property.is_list = true;
    property.count_type = *ct;
    property.type = *it;
  } else {
    auto t = ParsePlyType(type);
    words >> property.name;
    if (!t || property.name.empty()) {
      return Error{where + "unknown property type in '" + std::string(line) + "'"};
    }
    property.type = *t;
  }
  header.elements.back().properties.push_back(std::move(property));
  return OkStatus();
}

}  // namespace

std::optional<PlyType> ParsePlyType(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::kInt8;
  if (name == "uchar" || name == "uint8") return PlyType::kUInt8;
  if (name == "short" || name == "int16") return PlyType::kInt16;
  if (name == "ushort" || name == "uint16") return PlyType::kUInt16;
  if (name == "int" || name == "int32") return PlyType::kInt32;
  if (name == "uint" || name == "uint32") return PlyType::kUInt32;
  if (name == "float" || name == "float32") return PlyType::kFloat32;
  if (name == "double" || name == "float64") return PlyType::kFloat64;
  return std::nullopt;
}

Expected<PlyHeader> ParsePlyHeader(std::string_view bytes, const std::string& file) {
  PlyHeader header;
  std::size_t pos = 0;
  int line_no = 0;
  bool have_format = false;
  while (true) {
    if (pos >= bytes.size()) return Error{file + ": PLY header has no end_header line"};
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    pos = std::min(end + 1, bytes.size());
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::istringstream words{std::string(line)};
    std::string keyword;
    words >> keyword;
    const std::string where = file + ": header line " + std::to_string(line_no) + ": ";
    if (line_no == 1) {
      if (keyword != "ply") {
        return Error{file + ": not a PLY file (first line is '" + std::string(line.substr(0, 40)) +
                     "')"};
      }
      continue;
    }
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    Status parsed = OkStatus();
    if (keyword == "format") {
      parsed = ParseFormatLine(words, where, header);
      have_format = true;
    } else if (keyword == "element") {
      parsed = ParseElementLine(words, line, where, header);
    } else if (keyword == "property") {
      parsed = ParsePropertyLine(words, line, where, header);
    } else if (keyword == "end_header") {
      if (!have_format) return Error{file + ": PLY header has no format line"};
      header.body_offset = pos;
      header.header_lines = line_no;
      return header;
    } else {
      return Error{where + "unknown header keyword '" + keyword + "'"};
    }
    if (!parsed.ok()) return parsed.error();
  }
}

}  // namespace rio10
