// ReadMesh of render/mesh_io.h; the formats are in render/obj_io.cc, render/ply_reader.cc and
// render/ply_writer.cc, the labels in render/attach_labels.cc.
#include "render/mesh_io.h"

#include <algorithm>
#include <cctype>

namespace rio10 {

Expected<Mesh> ReadMesh(const std::filesystem::path& path, const PlyLabelNames& labels) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return ReadObjMesh(path);
  if (ext == ".ply") return ReadPlyMesh(path, labels);
  return Error{path.string() + ": unknown mesh format '" + ext + "' (.obj or .ply)"};
}

}  // namespace rio10
