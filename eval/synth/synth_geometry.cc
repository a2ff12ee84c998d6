#include "eval/synth/synth_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rio10 {
namespace {

int CellCount(double length_m, double cell_m) {
  if (cell_m <= 0) return 1;
  return std::max(1, static_cast<int>(std::ceil(length_m / cell_m - 1e-9)));
}

// Texture coordinate along an axis: cell-local when cells are used, else over the whole face.
double CellLocal(double along_m, int cell_index, double length_m, double cell_m) {
  if (cell_m <= 0) return along_m / length_m;
  return (along_m - cell_index * cell_m) / cell_m;
}

// Boundaries 0, cell, 2 cell, ..., length.
std::vector<double> CellBoundaries(double length_m, double cell_m) {
  const int n = CellCount(length_m, cell_m);
  std::vector<double> b(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i)
    b[static_cast<std::size_t>(i)] = std::min(length_m, i * (cell_m > 0 ? cell_m : length_m));
  b.back() = length_m;
  return b;
}

// A rectangle origin + [0, la] * axis_a + [0, lb] * axis_b; outward normal = axis_a x axis_b.
void AddRectangle(SynthSurface& surface, const SynthAtlas& atlas, const Eigen::Vector3d& origin,
                  const Eigen::Vector3d& axis_a, double la, const Eigen::Vector3d& axis_b,
                  double lb, SynthMaterial material, int shade, double cell_m) {
  const std::vector<double> ba = CellBoundaries(la, cell_m);
  const std::vector<double> bb = CellBoundaries(lb, cell_m);
  const int na = static_cast<int>(ba.size()), nb = static_cast<int>(bb.size());
  const int base = static_cast<int>(surface.vertices.size());
  for (int j = 0; j < nb; ++j) {
    for (int i = 0; i < na; ++i) {
      surface.vertices.push_back(origin + ba[static_cast<std::size_t>(i)] * axis_a +
                                 bb[static_cast<std::size_t>(j)] * axis_b);
    }
  }
  for (int j = 0; j + 1 < nb; ++j) {
    for (int i = 0; i + 1 < na; ++i) {
      const int v00 = base + j * na + i, v10 = v00 + 1, v01 = v00 + na, v11 = v01 + 1;
      const double s0 = CellLocal(ba[static_cast<std::size_t>(i)], i, la, cell_m);
      const double s1 = CellLocal(ba[static_cast<std::size_t>(i) + 1], i, la, cell_m);
      const double t0 = CellLocal(bb[static_cast<std::size_t>(j)], j, lb, cell_m);
      const double t1 = CellLocal(bb[static_cast<std::size_t>(j) + 1], j, lb, cell_m);
      const Eigen::Vector2f uv00 = atlas.Uv(material, shade, s0, t0);
      const Eigen::Vector2f uv10 = atlas.Uv(material, shade, s1, t0);
      const Eigen::Vector2f uv01 = atlas.Uv(material, shade, s0, t1);
      const Eigen::Vector2f uv11 = atlas.Uv(material, shade, s1, t1);
      surface.triangles.emplace_back(v00, v10, v11);
      surface.corner_uvs.insert(surface.corner_uvs.end(), {uv00, uv10, uv11});
      surface.triangles.emplace_back(v00, v11, v01);
      surface.corner_uvs.insert(surface.corner_uvs.end(), {uv00, uv11, uv01});
    }
  }
}

}  // namespace

void SynthSurface::Append(const SynthSurface& other) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const Eigen::Vector3i& t : other.triangles)
    triangles.push_back(t + Eigen::Vector3i::Constant(base));
  corner_uvs.insert(corner_uvs.end(), other.corner_uvs.begin(), other.corner_uvs.end());
}

void AddBox(SynthSurface& surface, const SynthAtlas& atlas, const Eigen::Vector3d& center,
            const Eigen::Vector3d& size, SynthMaterial material, double cell_m) {
  const Eigen::Vector3d lo = center - size / 2, hi = center + size / 2;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  const double sx = size.x(), sy = size.y(), sz = size.z();
  AddRectangle(surface, atlas, {hi.x(), lo.y(), lo.z()}, y, sy, z, sz, material, 1, cell_m);   // +X
  AddRectangle(surface, atlas, {lo.x(), hi.y(), lo.z()}, -y, sy, z, sz, material, 1, cell_m);  // -X
  AddRectangle(surface, atlas, {hi.x(), hi.y(), lo.z()}, -x, sx, z, sz, material, 2, cell_m);  // +Y
  AddRectangle(surface, atlas, {lo.x(), lo.y(), lo.z()}, x, sx, z, sz, material, 2, cell_m);   // -Y
  AddRectangle(surface, atlas, {lo.x(), lo.y(), hi.z()}, x, sx, y, sy, material, 0, cell_m);   // +Z
  AddRectangle(surface, atlas, {lo.x(), lo.y(), lo.z()}, y, sy, x, sx, material, 3, cell_m);   // -Z
}

void AddCylinder(SynthSurface& surface, const SynthAtlas& atlas, const Eigen::Vector3d& base_center,
                 double radius_m, double height_m, int segments, SynthMaterial material,
                 double cell_m) {
  const double circumference = 2 * std::numbers::pi * radius_m;
  const double segment_m = circumference / segments;
  const std::vector<double> bz = CellBoundaries(height_m, cell_m);
  auto ring_point = [&](int k, double z) {
    const double a = 2 * std::numbers::pi * k / segments;
    return Eigen::Vector3d(base_center.x() + radius_m * std::cos(a),
                           base_center.y() + radius_m * std::sin(a), base_center.z() + z);
  };
  for (int k = 0; k < segments; ++k) {
    const double a_mid = 2 * std::numbers::pi * (k + 0.5) / segments;
    const int shade = std::abs(std::cos(a_mid)) > std::abs(std::sin(a_mid)) ? 1 : 2;
    // Arc length texture coordinate, repeating every cell_m (or once around).
    const double arc0 = k * segment_m, arc1 = (k + 1) * segment_m;
    const double period = cell_m > 0 ? cell_m : circumference;
    const double cell_start = std::floor(arc0 / period + 1e-9) * period;
    const double s0 = (arc0 - cell_start) / period;
    const double s1 = std::min(1.0, (arc1 - cell_start) / period);
    for (std::size_t j = 0; j + 1 < bz.size(); ++j) {
      const double t0 = CellLocal(bz[j], static_cast<int>(j), height_m, cell_m);
      const double t1 = CellLocal(bz[j + 1], static_cast<int>(j), height_m, cell_m);
      const int base = static_cast<int>(surface.vertices.size());
      surface.vertices.push_back(ring_point(k, bz[j]));
      surface.vertices.push_back(ring_point(k + 1, bz[j]));
      surface.vertices.push_back(ring_point(k + 1, bz[j + 1]));
      surface.vertices.push_back(ring_point(k, bz[j + 1]));
      const Eigen::Vector2f uv00 = atlas.Uv(material, shade, s0, t0);
      const Eigen::Vector2f uv10 = atlas.Uv(material, shade, s1, t0);
      const Eigen::Vector2f uv11 = atlas.Uv(material, shade, s1, t1);
      const Eigen::Vector2f uv01 = atlas.Uv(material, shade, s0, t1);
      surface.triangles.emplace_back(base, base + 1, base + 2);
      surface.corner_uvs.insert(surface.corner_uvs.end(), {uv00, uv10, uv11});
      surface.triangles.emplace_back(base, base + 2, base + 3);
      surface.corner_uvs.insert(surface.corner_uvs.end(), {uv00, uv11, uv01});
    }
  }
  // Caps: fans around the centre, the disc mapped into the tile.
  for (const bool top : {true, false}) {
    const double z = top ? height_m : 0.0;
    const int shade = top ? 0 : 3;
    const int center = static_cast<int>(surface.vertices.size());
    surface.vertices.push_back(base_center + Eigen::Vector3d(0, 0, z));
    for (int k = 0; k < segments; ++k) surface.vertices.push_back(ring_point(k, z));
    const Eigen::Vector2f uvc = atlas.Uv(material, shade, 0.5, 0.5);
    for (int k = 0; k < segments; ++k) {
      const int a = center + 1 + k, b = center + 1 + (k + 1) % segments;
      const double ang_a = 2 * std::numbers::pi * k / segments;
      const double ang_b = 2 * std::numbers::pi * (k + 1) / segments;
      const Eigen::Vector2f uva =
          atlas.Uv(material, shade, 0.5 + 0.5 * std::cos(ang_a), 0.5 + 0.5 * std::sin(ang_a));
      const Eigen::Vector2f uvb =
          atlas.Uv(material, shade, 0.5 + 0.5 * std::cos(ang_b), 0.5 + 0.5 * std::sin(ang_b));
      if (top) {
        surface.triangles.emplace_back(center, a, b);
        surface.corner_uvs.insert(surface.corner_uvs.end(), {uvc, uva, uvb});
      } else {
        surface.triangles.emplace_back(center, b, a);
        surface.corner_uvs.insert(surface.corner_uvs.end(), {uvc, uvb, uva});
      }
    }
  }
}

void AddHeightSheet(SynthSurface& surface, const SynthAtlas& atlas, double x0, double y0,
                    double size_x, double size_y, int nx, int ny,
                    const std::function<double(double, double)>& height_m, SynthMaterial material) {
  const int base = static_cast<int>(surface.vertices.size());
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const double x = x0 + size_x * i / nx, y = y0 + size_y * j / ny;
      surface.vertices.emplace_back(x, y, height_m(x, y));
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int v00 = base + j * (nx + 1) + i, v10 = v00 + 1, v01 = v00 + nx + 1, v11 = v01 + 1;
      const double s0 = static_cast<double>(i) / nx, s1 = static_cast<double>(i + 1) / nx;
      const double t0 = static_cast<double>(j) / ny, t1 = static_cast<double>(j + 1) / ny;
      const Eigen::Vector2f uv00 = atlas.Uv(material, 0, s0, t0),
                            uv10 = atlas.Uv(material, 0, s1, t0);
      const Eigen::Vector2f uv01 = atlas.Uv(material, 0, s0, t1),
                            uv11 = atlas.Uv(material, 0, s1, t1);
      surface.triangles.emplace_back(v00, v10, v11);
      surface.corner_uvs.insert(surface.corner_uvs.end(), {uv00, uv10, uv11});
      surface.triangles.emplace_back(v00, v11, v01);
      surface.corner_uvs.insert(surface.corner_uvs.end(), {uv00, uv11, uv01});
    }
  }
}

}  // namespace rio10
