#include "render/mesh_io.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tiny_obj_loader.h>

#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nanoflann.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

#include "metrics/base/file_io.h"
#include "render/image_writers.h"
#include "render/obj_check.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

Expected<ColorImage> ReadTexture(const fs::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return Error{"cannot read: " + OIIO::geterror()};
  const OIIO::ImageSpec& spec = in->spec();
  const int channels = spec.nchannels;
  if (spec.width <= 0 || spec.height <= 0 || channels <= 0) return Error{"empty image"};
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(spec.width) * spec.height * channels);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, pixels.data())) {
    return Error{"cannot decode: " + in->geterror()};
  }
  ColorImage image(spec.width, spec.height);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const std::uint8_t* p = &pixels[i * channels];
    image.pixels[i] = channels >= 3 ? Rgb8{p[0], p[1], p[2]} : Rgb8{p[0], p[0], p[0]};
  }
  return image;
}

// ---------------------------------------------------------------------------------------------
// PLY. No Debian package reads custom PLY vertex properties by name (objectId, NYU40, ...), so
// this is a small reader of our own: header, then ASCII or binary little-endian records.

enum class PlyType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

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

int PlyTypeSize(PlyType type) {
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
  std::size_t body_offset = 0;
  int header_lines = 0;
};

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
    if (keyword == "format") {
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
      have_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      long long count = -1;
      words >> element.name >> count;
      if (element.name.empty() || count < 0 || words.fail()) {
        return Error{where + "malformed element line '" + std::string(line) + "'"};
      }
      element.count = static_cast<std::size_t>(count);
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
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
    } else if (keyword == "end_header") {
      if (!have_format) return Error{file + ": PLY header has no format line"};
      header.body_offset = pos;
      header.header_lines = line_no;
      return header;
    } else {
      return Error{where + "unknown header keyword '" + keyword + "'"};
    }
  }
}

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

// What to keep from the vertex and face elements. Elements that are not kept are still read
// through, so a truncated body is an error even when only the vertices are wanted.
struct PlyWanted {
  bool faces = true;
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
    if (is_face) polygon.push_back(static_cast<int>(value));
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
    } else if (element.name == "face" && wanted.faces) {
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

// ---------------------------------------------------------------------------------------------
// Writers.

void AppendFloat(std::string& out, float value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

void AppendInt(std::string& out, long long value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

template <typename T>
void AppendBinary(std::string& out, T value) {
  char buffer[sizeof(T)];
  std::memcpy(buffer, &value, sizeof(T));
  out.append(buffer, sizeof(T));
}

}  // namespace

Expected<Mesh> ReadObjMesh(const fs::path& obj_path) {
  const std::string file = obj_path.string();
  std::error_code ec;
  if (!fs::is_regular_file(obj_path, ec)) return Error{file + ": no such file"};
  {
    Expected<std::string> text = ReadFile(obj_path);
    if (!text.ok()) return text.error();
    if (Status checked = CheckObjText(*text, file); !checked.ok()) return checked.error();
  }
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  const fs::path dir = obj_path.has_parent_path() ? obj_path.parent_path() : fs::path(".");
  const std::string base_dir = dir.string() + "/";
  const bool loaded = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, file.c_str(),
                                       base_dir.c_str(), /*triangulate=*/true,
                                       /*default_vcols_fallback=*/false);
  if (!loaded) return Error{file + ": cannot parse OBJ: " + err + warn};
  if (warn.find("not found") != std::string::npos) {
    return Error{file + ": missing material library or material: " + warn};
  }
  Mesh mesh;
  const std::size_t n = attrib.vertices.size() / 3;
  mesh.vertices.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    mesh.vertices[i] = {attrib.vertices[3 * i], attrib.vertices[3 * i + 1],
                        attrib.vertices[3 * i + 2]};
  }
  if (attrib.colors.size() == attrib.vertices.size() && n > 0) {
    mesh.vertex_colors.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      auto c = [&](int k) {
        return static_cast<std::uint8_t>(
            std::clamp(std::lround(attrib.colors[3 * i + k] * 255.0), 0L, 255L));
      };
      mesh.vertex_colors[i] = {c(0), c(1), c(2)};
    }
  }
  const std::size_t uv_count = attrib.texcoords.size() / 2;
  const bool has_uvs = uv_count > 0;
  std::set<int> used_materials;
  for (const tinyobj::shape_t& shape : shapes) {
    const auto& indices = shape.mesh.indices;
    std::size_t offset = 0;
    for (std::size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      const int fv = shape.mesh.num_face_vertices[f];
      if (fv != 3) {
        return Error{file + ": face " + std::to_string(f) + " of shape '" + shape.name + "' has " +
                     std::to_string(fv) + " vertices after triangulation"};
      }
      Eigen::Vector3i triangle;
      for (int k = 0; k < 3; ++k) {
        const tinyobj::index_t& index = indices[offset + k];
        if (index.vertex_index < 0 || static_cast<std::size_t>(index.vertex_index) >= n) {
          return Error{file + ": triangle " + std::to_string(mesh.triangles.size()) +
                       " has vertex index " + std::to_string(index.vertex_index + 1) +
                       " out of range (" + std::to_string(n) + " vertices)"};
        }
        triangle[k] = index.vertex_index;
        if (has_uvs) {
          Eigen::Vector2f uv(0, 0);
          if (index.texcoord_index >= 0) {
            if (static_cast<std::size_t>(index.texcoord_index) >= uv_count) {
              return Error{file + ": triangle " + std::to_string(mesh.triangles.size()) +
                           " has texture coordinate index " +
                           std::to_string(index.texcoord_index + 1) + " out of range (" +
                           std::to_string(uv_count) + " vt lines)"};
            }
            uv = {attrib.texcoords[2 * index.texcoord_index],
                  attrib.texcoords[2 * index.texcoord_index + 1]};
          }
          mesh.corner_uvs.push_back(uv);
        }
      }
      mesh.triangles.push_back(triangle);
      if (f < shape.mesh.material_ids.size() && shape.mesh.material_ids[f] >= 0) {
        used_materials.insert(shape.mesh.material_ids[f]);
      }
      offset += 3;
    }
  }
  std::set<std::string> textures;
  std::string material_name;
  for (int m : used_materials) {
    if (m < static_cast<int>(materials.size()) && !materials[m].diffuse_texname.empty()) {
      textures.insert(materials[m].diffuse_texname);
      material_name = materials[m].name;
    }
  }
  if (textures.size() > 1) {
    return Error{file + ": the materials use " + std::to_string(textures.size()) +
                 " textures; one texture per mesh is supported"};
  }
  if (textures.size() == 1) {
    const fs::path texture_path = dir / *textures.begin();
    if (!fs::is_regular_file(texture_path, ec)) {
      return Error{file + ": missing texture '" + texture_path.string() +
                   "' (map_Kd of material '" + material_name + "')"};
    }
    Expected<ColorImage> texture = ReadTexture(texture_path);
    if (!texture.ok()) return Error{texture_path.string() + ": " + texture.message()};
    mesh.texture = std::move(texture.value());
    if (!has_uvs) mesh.corner_uvs.clear();
  } else {
    mesh.corner_uvs.clear();  // UVs without a texture are of no use to the renderer
  }
  return mesh;
}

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
  wanted.faces = false;
  wanted.instance_name = labels.instance;
  wanted.class_name = labels.class_id;
  wanted.require_labels = true;
  Expected<PlyData> data = ReadPly(ply_path, wanted);
  if (!data.ok()) return data.error();
  VertexLabels out;
  out.positions = std::move(data->positions);
  out.instance_ids = std::move(data->instance_ids);
  out.class_ids = std::move(data->class_ids);
  return out;
}

namespace {
struct LabelCloud {
  const std::vector<Eigen::Vector3f>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
}  // namespace

Expected<std::size_t> AttachLabels(Mesh& mesh, const VertexLabels& labels, double max_distance_m) {
  if (labels.instance_ids.size() != labels.positions.size() ||
      labels.class_ids.size() != labels.positions.size()) {
    return Error{"AttachLabels: label arrays do not match the labelled vertices"};
  }
  if (labels.positions.empty()) return Error{"AttachLabels: the labels have no vertices"};
  mesh.vertex_instance_ids.assign(mesh.vertices.size(), 0);
  mesh.vertex_class_ids.assign(mesh.vertices.size(), 0);
  const LabelCloud cloud{&labels.positions};
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, LabelCloud>,
                                                   LabelCloud, 3, std::uint32_t>;
  const Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const float max_sq = static_cast<float>(max_distance_m * max_distance_m);
  std::atomic<std::size_t> unmatched{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.vertices.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      std::size_t local = 0;
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        std::uint32_t nearest = 0;
                        float dist_sq = 0;
                        tree.knnSearch(mesh.vertices[i].data(), 1, &nearest, &dist_sq);
                        if (dist_sq > max_sq) {
                          ++local;
                          continue;
                        }
                        mesh.vertex_instance_ids[i] = labels.instance_ids[nearest];
                        mesh.vertex_class_ids[i] = labels.class_ids[nearest];
                      }
                      unmatched += local;
                    });
  return unmatched.load();
}

Expected<Mesh> ReadMesh(const fs::path& path, const PlyLabelNames& labels) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return ReadObjMesh(path);
  if (ext == ".ply") return ReadPlyMesh(path, labels);
  return Error{path.string() + ": unknown mesh format '" + ext + "' (.obj or .ply)"};
}

Status WriteObj(const Mesh& mesh, const fs::path& dir, const std::string& stem) {
  const std::string mtl_name = stem + ".refined.mtl";
  const std::string texture_name = stem + ".refined_0.png";
  const bool textured =
      !mesh.texture.empty() && mesh.corner_uvs.size() == 3 * mesh.triangles.size();
  const bool colored = mesh.vertex_colors.size() == mesh.vertices.size() && !mesh.vertices.empty();
  std::string obj;
  obj.reserve(mesh.vertices.size() * 40 + mesh.triangles.size() * 40);
  obj += "# written by rio10\nmtllib " + mtl_name + "\n";
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    obj += "v ";
    for (int k = 0; k < 3; ++k) {
      AppendFloat(obj, mesh.vertices[i][k]);
      obj += k < 2 ? " " : "";
    }
    if (colored) {
      const Rgb8& c = mesh.vertex_colors[i];
      for (std::uint8_t v : {c.r, c.g, c.b}) {
        obj += ' ';
        AppendFloat(obj, v / 255.0f);
      }
    }
    obj += '\n';
  }
  if (textured) {
    for (const Eigen::Vector2f& uv : mesh.corner_uvs) {
      obj += "vt ";
      AppendFloat(obj, uv.x());
      obj += ' ';
      AppendFloat(obj, uv.y());
      obj += '\n';
    }
  }
  obj += "usemtl material_0\n";
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    obj += 'f';
    for (int k = 0; k < 3; ++k) {
      obj += ' ';
      AppendInt(obj, mesh.triangles[t][k] + 1LL);
      if (textured) {
        obj += '/';
        AppendInt(obj, static_cast<long long>(3 * t + k + 1));
      }
    }
    obj += '\n';
  }
  std::string mtl = "newmtl material_0\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\n";
  if (textured) mtl += "map_Kd " + texture_name + "\n";
  if (textured) {
    Status s = WriteColorImage(dir / texture_name, mesh.texture);
    if (!s.ok()) return s;
  }
  if (Status s = WriteFileAtomically(dir / mtl_name, mtl); !s.ok()) return s;
  return WriteFileAtomically(dir / (stem + ".obj"), obj);
}

Status WritePly(const Mesh& mesh, const fs::path& path, bool binary) {
  PlyWriteOptions options;
  options.binary = binary;
  return WritePly(mesh, path, options);
}

Status WritePly(const Mesh& mesh, const fs::path& path, const PlyWriteOptions& options) {
  const std::size_t n = mesh.vertices.size();
  const bool colored = mesh.vertex_colors.size() == n && n > 0;
  const bool labelled = (mesh.vertex_instance_ids.size() == n ||
                         mesh.vertex_class_ids.size() == n || !options.extra_labels.empty()) &&
                        n > 0;
  // The labels.ply vertex properties, in the real files' order, plus any other extra names.
  struct LabelColumn {
    std::string name;
    PlyType type;
    const std::vector<std::uint16_t>* values;  // null = zeros
  };
  std::vector<LabelColumn> columns;
  if (labelled) {
    auto extra = [&](const std::string& name) -> const std::vector<std::uint16_t>* {
      auto it = options.extra_labels.find(name);
      return it == options.extra_labels.end() ? nullptr : &it->second;
    };
    auto own = [&](const std::vector<std::uint16_t>& v, const std::string& name) {
      return v.size() == n ? &v : extra(name);
    };
    columns.push_back({"objectId", PlyType::kUInt16, own(mesh.vertex_instance_ids, "objectId")});
    columns.push_back({"globalId", PlyType::kUInt16, own(mesh.vertex_class_ids, "globalId")});
    for (const char* name : {"NYU40", "Eigen13", "RIO27"}) {
      columns.push_back({name, PlyType::kUInt8, extra(name)});
    }
    for (const auto& [name, values] : options.extra_labels) {
      const bool known = std::any_of(columns.begin(), columns.end(),
                                     [&](const LabelColumn& c) { return c.name == name; });
      if (!known) columns.push_back({name, PlyType::kUInt16, &values});
    }
    for (const LabelColumn& c : columns) {
      if (c.values == nullptr) continue;
      if (c.values->size() != n) {
        return Error{path.string() + ": label '" + c.name + "' has " +
                     std::to_string(c.values->size()) + " values for " + std::to_string(n) +
                     " vertices"};
      }
      if (c.type == PlyType::kUInt8) {
        for (std::uint16_t v : *c.values) {
          if (v > 255) {
            return Error{path.string() + ": label '" + c.name + "' value " + std::to_string(v) +
                         " does not fit its uchar property"};
          }
        }
      }
    }
  }
  std::string out;
  out += "ply\nformat ";
  out += options.binary ? "binary_little_endian" : "ascii";
  out += " 1.0\ncomment written by rio10\nelement vertex " + std::to_string(n) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (colored) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const LabelColumn& c : columns) {
    out += std::string("property ") + (c.type == PlyType::kUInt8 ? "uchar " : "ushort ") + c.name +
           "\n";
  }
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + n * (options.binary ? 12 + 3 + 2 * columns.size() : 48) +
              mesh.triangles.size() * (options.binary ? 13 : 24));
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = mesh.vertices[i];
    if (options.binary) {
      for (int k = 0; k < 3; ++k) AppendBinary(out, p[k]);
      if (colored) {
        const Rgb8& c = mesh.vertex_colors[i];
        out += static_cast<char>(c.r);
        out += static_cast<char>(c.g);
        out += static_cast<char>(c.b);
      }
      for (const LabelColumn& c : columns) {
        const std::uint16_t v = c.values ? (*c.values)[i] : 0;
        if (c.type == PlyType::kUInt8) {
          out += static_cast<char>(static_cast<std::uint8_t>(v));
        } else {
          AppendBinary(out, v);
        }
      }
    } else {
      for (int k = 0; k < 3; ++k) {
        AppendFloat(out, p[k]);
        out += ' ';
      }
      if (colored) {
        const Rgb8& c = mesh.vertex_colors[i];
        for (std::uint8_t v : {c.r, c.g, c.b}) {
          AppendInt(out, v);
          out += ' ';
        }
      }
      for (const LabelColumn& c : columns) {
        AppendInt(out, c.values ? (*c.values)[i] : 0);
        out += ' ';
      }
      out.back() = '\n';
    }
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (options.binary) {
      out += static_cast<char>(3);
      for (int k = 0; k < 3; ++k) AppendBinary<std::int32_t>(out, t[k]);
    } else {
      out += "3";
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        AppendInt(out, t[k]);
      }
      out += '\n';
    }
  }
  return WriteFileAtomically(path, out);
}

}  // namespace rio10
