// A triangle mesh in world coordinates (metres, +Z up) with what the renderer can look up per
// hit: texture coordinates into one texture, per-vertex colour, per-vertex instance and class
// ids (from labels.ply), or the labels mesh the ids are rendered from. Produced by the mesh
// readers, AttachLabels (render/mesh_io.h) and the synthetic world generator.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "metrics/base/image.h"

namespace rio10 {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;   // world coordinates, metres
  std::vector<Eigen::Vector3i> triangles;  // vertex indices, counter-clockwise seen from outside
  // Optional per-corner texture coordinates (3 per triangle, u right, v up as in OBJ), and the
  // texture they index; empty when the mesh has none.
  std::vector<Eigen::Vector2f> corner_uvs;
  ColorImage texture;
  // Optional per-vertex attributes (same length as vertices, or empty).
  std::vector<Rgb8> vertex_colors;
  std::vector<std::uint16_t> vertex_instance_ids;  // 0 = none
  std::vector<std::uint16_t> vertex_class_ids;     // 0 = none
  // The labels mesh when the ids live on other triangles than these (a labels.ply whose
  // surface differs from mesh.obj's): its own vertices, triangles and per-vertex ids. The
  // renderer then takes instance and class ids from its triangles only (depth and colour still
  // from this mesh); null: the ids are this mesh's per-vertex ids above.
  std::shared_ptr<const Mesh> labels_mesh;
};

}  // namespace rio10
