// ReadObjMesh and WriteObj of render/mesh_io.h: OBJ with its MTL and one diffuse texture.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "metrics/base/file_io.h"
#include "metrics/base/image_decode.h"
#include "render/append_number.h"
#include "render/image_writers.h"
#include "render/mesh_io.h"
#include "render/obj_check.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

// The texture through metrics/base/image_decode.h (PNG or JPEG, as OpenImageIO read it before).
Expected<ColorImage> ReadTexture(const fs::path& path) {
  Expected<std::string> bytes = ReadFile(path);
  if (!bytes) return bytes.error();
  return DecodeTextureImage(*bytes, path.string());
}

struct LoadedObj {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
};

// The line check of render/obj_check.h, then tinyobjloader with its material libraries.
Expected<LoadedObj> LoadObj(const fs::path& obj_path, const fs::path& dir) {
  const std::string file = obj_path.string();
  std::error_code ec;
  if (!fs::is_regular_file(obj_path, ec)) return Error{file + ": no such file"};
  {
    Expected<std::string> text = ReadFile(obj_path);
    if (!text.ok()) return text.error();
    if (Status checked = CheckObjText(*text, file); !checked.ok()) return checked.error();
  }
  LoadedObj obj;
  std::string warn, err;
  const std::string base_dir = dir.string() + "/";
  const bool loaded =
      tinyobj::LoadObj(&obj.attrib, &obj.shapes, &obj.materials, &warn, &err, file.c_str(),
                       base_dir.c_str(), /*triangulate=*/true, /*default_vcols_fallback=*/false);
  if (!loaded) return Error{file + ": cannot parse OBJ: " + err + warn};
  if (warn.find("not found") != std::string::npos) {
    return Error{file + ": missing material library or material: " + warn};
  }
  return obj;
}

// Positions, and colours when every vertex has one.
void CopyVertices(const tinyobj::attrib_t& attrib, Mesh& mesh) {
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
}

// One corner of a triangle: its vertex index, and its UV into mesh.corner_uvs when there are any.
Status AddCorner(const tinyobj::index_t& index, const tinyobj::attrib_t& attrib,
                 const std::string& file, Mesh& mesh, int& vertex_index) {
  const std::size_t n = mesh.vertices.size();
  const std::size_t uv_count = attrib.texcoords.size() / 2;
  if (index.vertex_index < 0 || static_cast<std::size_t>(index.vertex_index) >= n) {
    return Error{file + ": triangle " + std::to_string(mesh.triangles.size()) +
                 " has vertex index " + std::to_string(index.vertex_index + 1) + " out of range (" +
                 std::to_string(n) + " vertices)"};
  }
  vertex_index = index.vertex_index;
  if (uv_count == 0) return OkStatus();
  Eigen::Vector2f uv(0, 0);
  if (index.texcoord_index >= 0) {
    if (static_cast<std::size_t>(index.texcoord_index) >= uv_count) {
      return Error{file + ": triangle " + std::to_string(mesh.triangles.size()) +
                   " has texture coordinate index " + std::to_string(index.texcoord_index + 1) +
                   " out of range (" + std::to_string(uv_count) + " vt lines)"};
    }
    uv = {attrib.texcoords[2 * index.texcoord_index],
          attrib.texcoords[2 * index.texcoord_index + 1]};
  }
  mesh.corner_uvs.push_back(uv);
  return OkStatus();
}

// The triangles of every shape; the materials the faces use into `used_materials`.
Status AddTriangles(const LoadedObj& obj, const std::string& file, Mesh& mesh,
                    std::set<int>& used_materials) {
  for (const tinyobj::shape_t& shape : obj.shapes) {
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
        Status corner = AddCorner(indices[offset + k], obj.attrib, file, mesh, triangle[k]);
        if (!corner.ok()) return corner;
      }
      mesh.triangles.push_back(triangle);
      if (f < shape.mesh.material_ids.size() && shape.mesh.material_ids[f] >= 0) {
        used_materials.insert(shape.mesh.material_ids[f]);
      }
      offset += 3;
    }
  }
  return OkStatus();
}

// The one diffuse texture of the used materials (none is fine; UVs are then dropped).
Status AttachTexture(const std::vector<tinyobj::material_t>& materials,
                     const std::set<int>& used_materials, const fs::path& dir,
                     const std::string& file, bool has_uvs, Mesh& mesh) {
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
    std::error_code ec;
    if (!fs::is_regular_file(texture_path, ec)) {
      return Error{file + ": missing texture '" + texture_path.string() +
                   "' (map_Kd of material '" + material_name + "')"};
    }
    Expected<ColorImage> texture = ReadTexture(texture_path);
    if (!texture.ok()) return texture.error();
    mesh.texture = std::move(texture.value());
    if (!has_uvs) mesh.corner_uvs.clear();
  } else {
    mesh.corner_uvs.clear();  // UVs without a texture are of no use to the renderer
  }
  return OkStatus();
}

}  // namespace

Expected<Mesh> ReadObjMesh(const fs::path& obj_path) {
  const std::string file = obj_path.string();
  const fs::path dir = obj_path.has_parent_path() ? obj_path.parent_path() : fs::path(".");
  Expected<LoadedObj> obj = LoadObj(obj_path, dir);
  if (!obj.ok()) return obj.error();
  Mesh mesh;
  CopyVertices(obj->attrib, mesh);
  std::set<int> used_materials;
  if (Status added = AddTriangles(*obj, file, mesh, used_materials); !added.ok()) {
    return added.error();
  }
  const bool has_uvs = obj->attrib.texcoords.size() / 2 > 0;
  Status textured = AttachTexture(obj->materials, used_materials, dir, file, has_uvs, mesh);
  if (!textured.ok()) return textured.error();
  return mesh;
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

}  // namespace rio10
