// The PLY header (element and property declarations) shared by the PLY reader and writer of
// render/mesh_io.h. No Debian package reads custom PLY vertex properties by name (objectId,
// NYU40, ...), so this is a small reader of our own.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"

namespace rio10 {

enum class PlyType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

// "uchar" / "uint8" etc.; nullopt for an unknown name.
std::optional<PlyType> ParsePlyType(std::string_view name);

inline int PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUInt8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
  int Find(std::string_view name) const {
    for (std::size_t i = 0; i < properties.size(); ++i) {
      if (properties[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
  std::string PropertyList() const {
    std::string names;
    for (const auto& p : properties) names += (names.empty() ? "" : " ") + p.name;
    return names;
  }
};

struct PlyHeader {
  bool binary = false;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;  // bytes from the start of the file to the first body byte
  int header_lines = 0;
};

// The header at the start of `bytes`; errors name `file` and the header line.
Expected<PlyHeader> ParsePlyHeader(std::string_view bytes, const std::string& file);

}  // namespace rio10
