// WritePly of render/mesh_io.h: the labels.ply layout, binary little-endian or ASCII.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "metrics/base/file_io.h"
#include "render/append_number.h"
#include "render/mesh_io.h"
#include "render/ply_header.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

struct LabelColumn {
  std::string name;
  PlyType type;
  const std::vector<std::uint16_t>* values;  // null = zeros
};

// The labels.ply vertex properties, in the real files' order, plus any other extra names.
std::vector<LabelColumn> LabelColumns(const Mesh& mesh, const PlyWriteOptions& options) {
  const std::size_t n = mesh.vertices.size();
  auto extra = [&](const std::string& name) -> const std::vector<std::uint16_t>* {
    auto it = options.extra_labels.find(name);
    return it == options.extra_labels.end() ? nullptr : &it->second;
  };
  auto own = [&](const std::vector<std::uint16_t>& v, const std::string& name) {
    return v.size() == n ? &v : extra(name);
  };
  std::vector<LabelColumn> columns;
  columns.push_back({"objectId", PlyType::kUInt16, own(mesh.vertex_instance_ids, "objectId")});
  columns.push_back({"globalId", PlyType::kUInt16, own(mesh.vertex_class_ids, "globalId")});
  for (const char* name : {"NYU40", "Eigen13", "RIO27"}) {
    columns.push_back({name, PlyType::kUInt8, extra(name)});
  }
  for (const auto& [extra_name, values] : options.extra_labels) {
    const std::string& name = extra_name;  // clang 14 cannot capture a structured binding
    const bool known = std::any_of(columns.begin(), columns.end(),
                                   [&](const LabelColumn& c) { return c.name == name; });
    if (!known) columns.push_back({name, PlyType::kUInt16, &values});
  }
  return columns;
}

// Every column has one value per vertex, and the uchar ones fit.
Status CheckLabelColumns(const std::vector<LabelColumn>& columns, std::size_t n,
                         const fs::path& path) {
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
  return OkStatus();
}

std::string PlyHeaderText(const Mesh& mesh, bool binary, bool colored,
                          const std::vector<LabelColumn>& columns) {
  std::string out;
  out += "ply\nformat ";
  out += binary ? "binary_little_endian" : "ascii";
  out += " 1.0\ncomment written by rio10\nelement vertex " + std::to_string(mesh.vertices.size()) +
         "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (colored) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const LabelColumn& c : columns) {
    out += std::string("property ") + (c.type == PlyType::kUInt8 ? "uchar " : "ushort ") + c.name +
           "\n";
  }
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  return out;
}

void AppendBinaryVertex(const Mesh& mesh, std::size_t i, bool colored,
                        const std::vector<LabelColumn>& columns, std::string& out) {
  const Eigen::Vector3f& p = mesh.vertices[i];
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
}

void AppendAsciiVertex(const Mesh& mesh, std::size_t i, bool colored,
                       const std::vector<LabelColumn>& columns, std::string& out) {
  const Eigen::Vector3f& p = mesh.vertices[i];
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

void AppendFaces(const std::vector<Eigen::Vector3i>& triangles, bool binary, std::string& out) {
  for (const Eigen::Vector3i& t : triangles) {
    if (binary) {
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
}

}  // namespace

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
  std::vector<LabelColumn> columns;
  if (labelled) {
    columns = LabelColumns(mesh, options);
    if (Status checked = CheckLabelColumns(columns, n, path); !checked.ok()) return checked;
  }
  std::string out = PlyHeaderText(mesh, options.binary, colored, columns);
  out.reserve(out.size() + n * (options.binary ? 12 + 3 + 2 * columns.size() : 48) +
              mesh.triangles.size() * (options.binary ? 13 : 24));
  for (std::size_t i = 0; i < n; ++i) {
    if (options.binary) {
      AppendBinaryVertex(mesh, i, colored, columns, out);
    } else {
      AppendAsciiVertex(mesh, i, colored, columns, out);
    }
  }
  AppendFaces(mesh.triangles, options.binary, out);
  return WriteFileAtomically(path, out);
}

}  // namespace rio10
