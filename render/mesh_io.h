// Reading and writing the scan meshes of the RIO10 layout (docs/FORMATS.md#dataset-layout):
//   models/seqXX_YY/mesh.obj + mesh.refined.mtl + mesh.refined_0.png   textured mesh
//   models/seqXX_YY/labels.ply    same surface, per-vertex ids as custom PLY properties
// Coordinates are world metres, +Z up. Every error names the file and says what is malformed.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "metrics/base/expected.h"
#include "render/mesh.h"

namespace rio10 {

// Which labels.ply vertex properties hold the ids (looked up by name; any integer type).
// Real RIO10/3RScan files carry objectId, globalId, NYU40, Eigen13 and RIO27. The instance id
// is objectId (what the semantics/*.instances.png images hold); the class id defaults to
// globalId, the finest category id (3RScan's global label index, which NYU40, Eigen13 and
// RIO27 coarsen), so no distinction is lost; pass "NYU40" etc. to get a coarser one.
struct PlyLabelNames {
  std::string instance = "objectId";
  std::string class_id = "globalId";
};

// OBJ with its MTL and one diffuse texture (tinyobjloader, after the line check of
// render/obj_check.h; the texture, PNG or JPEG, through metrics/base/image_decode.h).
// Polygons are fan-triangulated; vertices keep the file's order. Vertex colours ("v x y z r g
// b") are kept when every vertex has one. Fails when the file, a referenced material library
// or texture is missing, an index is out of range, or materials use more than one texture.
Expected<Mesh> ReadObjMesh(const std::filesystem::path& obj_path);

// PLY (ASCII or binary little-endian): x y z (float or double), optional red green blue
// (uchar), faces as a list property `vertex_indices` (or `vertex_index`), polygons
// fan-triangulated. Label properties named in `labels` are read when present (both optional
// here; use ReadPlyLabels to require them).
Expected<Mesh> ReadPlyMesh(const std::filesystem::path& ply_path, const PlyLabelNames& labels = {});

// A labels.ply: positions, the two id properties (which must exist) and its faces
// (fan-triangulated; empty when the file has none). The whole body is read, so a truncated
// file or a face with an index out of range is an error.
struct VertexLabels {
  std::vector<Eigen::Vector3f> positions;  // world metres
  std::vector<std::uint16_t> instance_ids;
  std::vector<std::uint16_t> class_ids;
  std::vector<Eigen::Vector3i> triangles;  // vertex indices into positions
};
Expected<VertexLabels> ReadPlyLabels(const std::filesystem::path& ply_path,
                                     const PlyLabelNames& labels = {});

// Gives `mesh` the ids of `labels` under the one label rule of the rendered views
// (docs/FORMATS.md#meshes-and-rendered-views, as the 3RScan renderer does): instance and class ids
// come from the labels mesh's own triangles, a ray hit taking the id of the hit triangle's corner
// with the largest barycentric weight (render/render_scene.h). With faces in `labels`:
//   - the same surface as `mesh` (same vertex count, the same triangles, every vertex within
//     kSameSurfaceToleranceM): the ids are copied vertex by vertex, so one ray cast gives
//     depth, colour and ids;
//   - another surface: mesh.labels_mesh holds the labels mesh (and mesh's per-vertex ids are
//     cleared); the ids come from a second ray cast against its triangles.
// Without faces (a point list): every mesh vertex takes the ids of the nearest labelled
// vertex (nanoflann k-d tree); among equidistant ones (coincident vertices where a wall meets
// the floor) the smallest labels.ply vertex index wins, so the result does not depend on the
// search order. A vertex farther than `max_distance_m` from every labelled vertex gets id 0.
// Returns the number of such vertices (0 with faces).
Expected<std::size_t> AttachLabels(Mesh& mesh, const VertexLabels& labels,
                                   double max_distance_m = 0.02);
inline constexpr double kSameSurfaceToleranceM = 1e-5;

// The number of faces a PLY file declares, from its header alone (0 without a face element):
// which case of AttachLabels a labels.ply gets, without reading its body.
Expected<std::size_t> PlyFaceCount(const std::filesystem::path& ply_path);

// ReadObjMesh or ReadPlyMesh by extension (.obj / .ply, case-insensitive).
Expected<Mesh> ReadMesh(const std::filesystem::path& path, const PlyLabelNames& labels = {});

// Writes DIR/STEM.obj, DIR/STEM.refined.mtl and (if the mesh has a texture) DIR/STEM.refined_0.png,
// the RIO10 layout for STEM = "mesh". Vertex colours go into "v x y z r g b" lines. Each file is
// written to a temporary sibling and renamed into place.
Status WriteObj(const Mesh& mesh, const std::filesystem::path& dir, const std::string& stem);

// Writes a PLY with x y z (float), red green blue (uchar, if the mesh has colours) and, if the
// mesh has ids, the labels.ply properties: objectId (ushort) = instance id, globalId (ushort)
// = class id, and NYU40, Eigen13, RIO27 (uchar) taken from `extra_labels` when given there
// (same length as the vertices) and 0 otherwise. Faces as `list uchar int vertex_indices`.
struct PlyWriteOptions {
  bool binary = true;  // binary little-endian, else ASCII
  std::map<std::string, std::vector<std::uint16_t>> extra_labels;  // name -> per-vertex value
};
Status WritePly(const Mesh& mesh, const std::filesystem::path& path,
                const PlyWriteOptions& options);
Status WritePly(const Mesh& mesh, const std::filesystem::path& path, bool binary = true);

}  // namespace rio10
