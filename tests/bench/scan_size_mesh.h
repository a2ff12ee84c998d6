// Bench only: a synthetic room mesh brought to the size of a 3RScan scan, so the stats bench
// can run at realistic scale (docs/PERFORMANCE.md, "Stats: per-frame cost"). Each triangle is
// split into four at its edge midpoints, `levels` times (x4 triangles per level; shared edges
// share their midpoint); texture coordinates, vertex colours and ids follow (a midpoint takes
// the ids of its lower-index end), and the texture is resampled (nearest texel) to the size
// asked, which leaves the image on the surface unchanged.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "metrics/camera.h"
#include "render/mesh.h"

namespace rio10::bench {

inline Mesh SubdividedMesh(const Mesh& in, int levels) {
  Mesh mesh = in;
  for (int level = 0; level < levels; ++level) {
    Mesh out;
    out.vertices = mesh.vertices;
    out.vertex_colors = mesh.vertex_colors;
    out.vertex_instance_ids = mesh.vertex_instance_ids;
    out.vertex_class_ids = mesh.vertex_class_ids;
    out.texture = std::move(mesh.texture);
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      const std::pair<int, int> key{std::min(a, b), std::max(a, b)};
      if (const auto it = midpoints.find(key); it != midpoints.end()) return it->second;
      const int index = static_cast<int>(out.vertices.size());
      out.vertices.push_back(0.5f * (mesh.vertices[a] + mesh.vertices[b]));
      if (!mesh.vertex_colors.empty()) {
        const Rgb8 ca = mesh.vertex_colors[a], cb = mesh.vertex_colors[b];
        out.vertex_colors.push_back({static_cast<std::uint8_t>((ca.r + cb.r) / 2),
                                     static_cast<std::uint8_t>((ca.g + cb.g) / 2),
                                     static_cast<std::uint8_t>((ca.b + cb.b) / 2)});
      }
      if (!mesh.vertex_instance_ids.empty()) {
        out.vertex_instance_ids.push_back(mesh.vertex_instance_ids[key.first]);
      }
      if (!mesh.vertex_class_ids.empty()) {
        out.vertex_class_ids.push_back(mesh.vertex_class_ids[key.first]);
      }
      midpoints.emplace(key, index);
      return index;
    };
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const Eigen::Vector3i& tri = mesh.triangles[t];
      const int ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]),
                ca = midpoint(tri[2], tri[0]);
      out.triangles.push_back({tri[0], ab, ca});
      out.triangles.push_back({ab, tri[1], bc});
      out.triangles.push_back({ca, bc, tri[2]});
      out.triangles.push_back({ab, bc, ca});
      if (!mesh.corner_uvs.empty()) {
        const Eigen::Vector2f* uv = &mesh.corner_uvs[3 * t];
        const Eigen::Vector2f uab = 0.5f * (uv[0] + uv[1]), ubc = 0.5f * (uv[1] + uv[2]),
                              uca = 0.5f * (uv[2] + uv[0]);
        for (const Eigen::Vector2f& c :
             {uv[0], uab, uca, uab, uv[1], ubc, uca, ubc, uv[2], uab, ubc, uca}) {
          out.corner_uvs.push_back(c);
        }
      }
    }
    mesh = std::move(out);
  }
  return mesh;
}

inline ColorImage ResampledTexture(const ColorImage& texture, int width_px, int height_px) {
  ColorImage out(width_px, height_px);
  for (int row = 0; row < height_px; ++row) {
    const int source_row = static_cast<int>(static_cast<long>(row) * texture.height / height_px);
    for (int col = 0; col < width_px; ++col) {
      const int source_col = static_cast<int>(static_cast<long>(col) * texture.width / width_px);
      out.at(col, row) = texture.at(source_col, source_row);
    }
  }
  return out;
}

// `count` poses along the path through `poses` (slerp and linear between consecutive ones).
inline std::vector<Pose> DensePath(const std::vector<Pose>& poses, int count) {
  std::vector<Pose> out;
  const int spans = static_cast<int>(poses.size()) - 1;
  for (int i = 0; i < count; ++i) {
    const double s = static_cast<double>(i) * spans / std::max(1, count - 1);
    const int j = std::min(static_cast<int>(s), std::max(0, spans - 1));
    const double f = spans > 0 ? s - j : 0.0;
    const Pose& a = poses[j];
    const Pose& b = poses[std::min(j + 1, spans)];
    Pose p;
    p.rotation = a.rotation.slerp(f, b.rotation).normalized();
    p.translation = (1 - f) * a.translation + f * b.translation;
    out.push_back(p);
  }
  return out;
}

}  // namespace rio10::bench
