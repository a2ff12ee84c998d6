// ReadPlyMesh and ReadPlyLabels of render/mesh_io.h: the PLY body, ASCII or binary
// little-endian, after the header of render/ply_header.h.
#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>

#include "metrics/base/file_io.h"
#include "render/mesh_io.h"
#include "render/ply_header.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

// Reads the values of a PLY body one at a time, as doubles (exact for every PLY integer type).
class PlyBinaryReader {
 public:
  PlyBinaryReader(std::string_view body) : p_(body.data()), end_(body.data() + body.size()) {}
  bool Next(PlyType type, double& out) {
    const int size = PlyTypeSize(type);
    if (end_ - p_ < size) return false;
    static_assert(std::endian::native == std::endian::little, "PLY reader assumes little endian");
    switch (type) {
      case PlyType::kInt8:
        out = Load<std::int8_t>();
        break;
      case PlyType::kUInt8:
        out = Load<std::uint8_t>();
        break;
      case PlyType::kInt16:
        out = Load<std::int16_t>();
        break;
      case PlyType::kUInt16:
        out = Load<std::uint16_t>();
        break;
      case PlyType::kInt32:
        out = Load<std::int32_t>();
        break;
      case PlyType::kUInt32:
        out = Load<std::uint32_t>();
        break;
      case PlyType::kFloat32:
        out = Load<float>();
        break;
      case PlyType::kFloat64:
        out = Load<double>();
        break;
    }
    p_ += size;
    return true;
  }
  std::string Where() const { return ""; }
  bool AtEnd() const { return p_ == end_; }

 private:
  template <typename T>
  double Load() const {
    T value;
    std::memcpy(&value, p_, sizeof(T));
    return static_cast<double>(value);
  }
  const char* p_;
  const char* end_;
};

class PlyAsciiReader {
 public:
  PlyAsciiReader(std::string_view body, int first_line)
      : p_(body.data()), end_(body.data() + body.size()), line_(first_line) {}
  // False at the end of the file; sets bad_token_ for something that is not a number.
  bool Next(PlyType, double& out) {
    while (p_ < end_ && std::isspace(static_cast<unsigned char>(*p_))) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    if (p_ == end_) return false;
    const char* start = p_;
    while (p_ < end_ && !std::isspace(static_cast<unsigned char>(*p_))) ++p_;
    const auto [ptr, ec] = std::from_chars(start, p_, out);
    if (ec != std::errc() || ptr != p_) {
      bad_token_ =
          std::string(start, static_cast<std::size_t>(std::min<std::ptrdiff_t>(p_ - start, 40)));
      return false;
    }
    return true;
  }
  std::string Where() const { return "line " + std::to_string(line_) + ": "; }
  const std::string& bad_token() const { return bad_token_; }
  bool AtEnd() const {
    const char* p = p_;
    while (p < end_ && std::isspace(static_cast<unsigned char>(*p))) ++p;
    return p == end_;
  }

 private:
  const char* p_;
  const char* end_;
  int line_;
  std::string bad_token_;
};

// What to keep from the vertex element (faces are always kept). Other elements are still
// read through, so a truncated body is an error.
struct PlyWanted {
  std::string instance_name, class_name;
  bool require_labels = false;
};

struct PlyData {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Rgb8> colors;
  std::vector<std::uint16_t> instance_ids, class_ids;
  std::vector<Eigen::Vector3i> triangles;
};

// Which part of PlyData each property of an element fills.
struct PropertySlots {
  std::vector<int> slot;  // 0-2 xyz, 3-5 rgb, 6 instance, 7 class, 8 face indices, -1 skip
  double color_scale = 1.0;
};
constexpr int kFaceSlot = 8;

bool HasSlot(const PropertySlots& slots, int s) {
  return std::find(slots.slot.begin(), slots.slot.end(), s) != slots.slot.end();
}

// The vertex properties wanted (xyz, colour, labels); sizes the arrays of `data`.
Expected<PropertySlots> VertexSlots(const PlyElement& element, const PlyWanted& wanted,
                                    const std::string& file, PlyData& data) {
  PropertySlots slots{std::vector<int>(element.properties.size(), -1), 1.0};
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const int i = element.Find(axes[a]);
    if (i < 0 || element.properties[i].is_list) {
      return Error{file + ": element vertex has no property '" + axes[a] +
                   "' (properties: " + element.PropertyList() + ")"};
    }
    slots.slot[i] = a;
  }
  const std::array<std::array<const char*, 3>, 2> color_names = {
      {{"red", "green", "blue"}, {"diffuse_red", "diffuse_green", "diffuse_blue"}}};
  for (const auto& names : color_names) {
    const int r = element.Find(names[0]), g = element.Find(names[1]), b = element.Find(names[2]);
    if (r >= 0 && g >= 0 && b >= 0) {
      slots.slot[r] = 3;
      slots.slot[g] = 4;
      slots.slot[b] = 5;
      const PlyType t = element.properties[r].type;
      if (t == PlyType::kFloat32 || t == PlyType::kFloat64) slots.color_scale = 255.0;
      break;
    }
  }
  const std::pair<const std::string*, int> labels[2] = {{&wanted.instance_name, 6},
                                                        {&wanted.class_name, 7}};
  for (const auto& [name, s] : labels) {
    if (name->empty()) continue;
    const int i = element.Find(*name);
    if (i < 0 || element.properties[i].is_list) {
      if (wanted.require_labels) {
        return Error{file + ": element vertex has no property '" + *name +
                     "' (properties: " + element.PropertyList() + ")"};
      }
      continue;
    }
    slots.slot[i] = s;
  }
  data.positions.resize(element.count);
  if (HasSlot(slots, 3)) data.colors.resize(element.count);
  if (HasSlot(slots, 6)) data.instance_ids.resize(element.count);
  if (HasSlot(slots, 7)) data.class_ids.resize(element.count);
  return slots;
}

Expected<PropertySlots> FaceSlots(const PlyElement& element, const std::string& file,
                                  PlyData& data) {
  PropertySlots slots{std::vector<int>(element.properties.size(), -1), 1.0};
  int i = element.Find("vertex_indices");
  if (i < 0) i = element.Find("vertex_index");
  if (i < 0 || !element.properties[i].is_list) {
    return Error{file + ": element face has no list property 'vertex_indices' (properties: " +
                 element.PropertyList() + ")"};
  }
  slots.slot[i] = kFaceSlot;
  data.triangles.reserve(element.count);
  return slots;
}

template <typename Reader>
Error MissingValue(Reader& reader, const std::string& file, const PlyElement& element,
                   std::size_t record, const PlyProperty& property) {
  if constexpr (std::is_same_v<Reader, PlyAsciiReader>) {
    if (!reader.bad_token().empty()) {
      return Error{file + ": " + reader.Where() + "expected a number for property '" +
                   property.name + "' of " + element.name + " " + std::to_string(record) +
                   ", found '" + reader.bad_token() + "'"};
    }
  }
  return Error{
      file + ": " + reader.Where() +
      (std::is_same_v<Reader, PlyBinaryReader> ? "truncated binary body" : "file ends early") +
      ": " + element.name + " " + std::to_string(record) + " of " + std::to_string(element.count) +
      " (property '" + property.name + "') is missing"};
}

// A list property; for the face indices, its fan of triangles into `data`.
template <typename Reader>
Status ReadListProperty(Reader& reader, const std::string& file, const PlyElement& element,
                        std::size_t record, const PlyProperty& property, bool is_face,
                        std::vector<int>& polygon, PlyData& data) {
  double value = 0;
  if (!reader.Next(property.count_type, value)) {
    return MissingValue(reader, file, element, record, property);
  }
  if (!(value >= 0) || value > 1e6) {
    return Error{file + ": " + reader.Where() + element.name + " " + std::to_string(record) +
                 ": bad list length " + std::to_string(value)};
  }
  const int n = static_cast<int>(value);
  polygon.clear();
  for (int k = 0; k < n; ++k) {
    if (!reader.Next(property.type, value)) {
      return MissingValue(reader, file, element, record, property);
    }
    if (!is_face) continue;
    if (!(value >= 0 && value < static_cast<double>(std::numeric_limits<int>::max()))) {
      return Error{file + ": " + reader.Where() + "face " + std::to_string(record) +
                   " has vertex index " + std::to_string(value) + " out of range"};
    }
    polygon.push_back(static_cast<int>(value));
  }
  if (!is_face) return OkStatus();
  if (n < 3) {
    return Error{file + ": " + reader.Where() + "face " + std::to_string(record) + " has " +
                 std::to_string(n) + " vertices (need at least 3)"};
  }
  for (int k = 0; k < n; ++k) {
    if (polygon[k] < 0 || static_cast<std::size_t>(polygon[k]) >= data.positions.size()) {
      return Error{file + ": " + reader.Where() + "face " + std::to_string(record) +
                   " has vertex index " + std::to_string(polygon[k]) + " out of range (" +
                   std::to_string(data.positions.size()) + " vertices)"};
    }
  }
  for (int k = 1; k + 1 < n; ++k) {
    data.triangles.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
  }
  return OkStatus();
}

// One scalar value into its slot (position, colour or label id).
template <typename Reader>
Status StoreScalar(Reader& reader, const std::string& file, const PropertySlots& slots, int s,
                   std::size_t record, const PlyProperty& property, double value, PlyData& data) {
  if (s < 3) {
    data.positions[record][s] = static_cast<float>(value);
    return OkStatus();
  }
  if (s < 6) {
    if (!std::isfinite(value)) {
      return Error{file + ": " + reader.Where() + "vertex " + std::to_string(record) +
                   ": colour property '" + property.name + "' is " + std::to_string(value)};
    }
    const double c = std::clamp(std::round(value * slots.color_scale), 0.0, 255.0);
    std::uint8_t* rgb = &data.colors[record].r;
    rgb[s - 3] = static_cast<std::uint8_t>(c);
    return OkStatus();
  }
  if (!(value >= 0) || value > 65535 || value != std::floor(value)) {
    return Error{file + ": " + reader.Where() + "vertex " + std::to_string(record) +
                 ": property '" + property.name + "' value " + std::to_string(value) +
                 " is not an id in 0..65535"};
  }
  (s == 6 ? data.instance_ids : data.class_ids)[record] = static_cast<std::uint16_t>(value);
  return OkStatus();
}

template <typename Reader>
Status ReadElement(Reader& reader, const std::string& file, const PlyElement& element,
                   const PropertySlots& slots, PlyData& data) {
  std::vector<int> polygon;
  for (std::size_t record = 0; record < element.count; ++record) {
    for (std::size_t pi = 0; pi < element.properties.size(); ++pi) {
      const PlyProperty& property = element.properties[pi];
      const int s = slots.slot[pi];
      if (property.is_list) {
        Status list = ReadListProperty(reader, file, element, record, property, s == kFaceSlot,
                                       polygon, data);
        if (!list.ok()) return list;
        continue;
      }
      double value = 0;
      if (!reader.Next(property.type, value)) {
        return MissingValue(reader, file, element, record, property);
      }
      if (s < 0) continue;
      Status stored = StoreScalar(reader, file, slots, s, record, property, value, data);
      if (!stored.ok()) return stored;
    }
  }
  return OkStatus();
}

template <typename Reader>
Status ReadPlyBody(Reader& reader, const PlyHeader& header, const PlyWanted& wanted,
                   const std::string& file, PlyData& data) {
  bool saw_vertex = false;
  for (const PlyElement& element : header.elements) {
    Expected<PropertySlots> slots =
        PropertySlots{std::vector<int>(element.properties.size(), -1), 1.0};
    if (element.name == "vertex") {
      saw_vertex = true;
      slots = VertexSlots(element, wanted, file, data);
    } else if (element.name == "face") {
      slots = FaceSlots(element, file, data);
    }
    if (!slots.ok()) return slots.error();
    if (Status read = ReadElement(reader, file, element, *slots, data); !read.ok()) return read;
  }
  if (!saw_vertex) return Error{file + ": PLY has no 'vertex' element"};
  return OkStatus();
}

Expected<PlyData> ReadPly(const fs::path& path, const PlyWanted& wanted) {
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return Error{file + ": no such file"};
  Expected<std::string> bytes = ReadFile(path);
  if (!bytes.ok()) return bytes.error();
  Expected<PlyHeader> header = ParsePlyHeader(*bytes, file);
  if (!header.ok()) return header.error();
  const std::string_view body = std::string_view(*bytes).substr(header->body_offset);
  PlyData data;
  Status status = OkStatus();
  if (header->binary) {
    PlyBinaryReader reader(body);
    status = ReadPlyBody(reader, *header, wanted, file, data);
  } else {
    PlyAsciiReader reader(body, header->header_lines + 1);
    status = ReadPlyBody(reader, *header, wanted, file, data);
  }
  if (!status.ok()) return status.error();
  return data;
}

}  // namespace

Expected<Mesh> ReadPlyMesh(const fs::path& ply_path, const PlyLabelNames& labels) {
  PlyWanted wanted;
  wanted.instance_name = labels.instance;
  wanted.class_name = labels.class_id;
  Expected<PlyData> data = ReadPly(ply_path, wanted);
  if (!data.ok()) return data.error();
  Mesh mesh;
  mesh.vertices = std::move(data->positions);
  mesh.triangles = std::move(data->triangles);
  mesh.vertex_colors = std::move(data->colors);
  mesh.vertex_instance_ids = std::move(data->instance_ids);
  mesh.vertex_class_ids = std::move(data->class_ids);
  return mesh;
}

Expected<VertexLabels> ReadPlyLabels(const fs::path& ply_path, const PlyLabelNames& labels) {
  PlyWanted wanted;
  wanted.instance_name = labels.instance;
  wanted.class_name = labels.class_id;
  wanted.require_labels = true;
  Expected<PlyData> data = ReadPly(ply_path, wanted);
  if (!data.ok()) return data.error();
  VertexLabels out;
  out.positions = std::move(data->positions);
  out.instance_ids = std::move(data->instance_ids);
  out.class_ids = std::move(data->class_ids);
  out.triangles = std::move(data->triangles);
  return out;
}

}  // namespace rio10
