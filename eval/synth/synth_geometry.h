// Textured primitive geometry of the synthetic world: boxes, cylinders and height-field sheets
// built in an object's own frame (metres, +Z up), with texture coordinates into the shared
// atlas (eval/synth/synth_texture.h). Large faces are cut into cells of `cell_m` so that the
// texture tile repeats with the geometry instead of being stretched.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "eval/synth/synth_texture.h"

namespace rio10 {

// A triangle soup with per-corner texture coordinates, in one frame.
struct SynthSurface {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;   // counter-clockwise seen from outside
  std::vector<Eigen::Vector2f> corner_uvs;  // 3 per triangle

  void Append(const SynthSurface& other);
};

// An axis-aligned box [center - size/2, center + size/2]. Each face gets the shade level of its
// direction (top 0, +-X 1, +-Y 2, bottom 3). `cell_m` <= 0: one tile per face.
void AddBox(SynthSurface& surface, const SynthAtlas& atlas, const Eigen::Vector3d& center,
            const Eigen::Vector3d& size, SynthMaterial material, double cell_m);
// A vertical cylinder (axis +Z) from base_center up by height_m, `segments` sides, capped.
void AddCylinder(SynthSurface& surface, const SynthAtlas& atlas, const Eigen::Vector3d& base_center,
                 double radius_m, double height_m, int segments, SynthMaterial material,
                 double cell_m);
// A sheet over [x0, x0 + size_x] x [y0, y0 + size_y] at height height_m(x, y), cut into
// nx x ny quads, one texture tile stretched over the whole sheet; facing up.
void AddHeightSheet(SynthSurface& surface, const SynthAtlas& atlas, double x0, double y0,
                    double size_x, double size_y, int nx, int ny,
                    const std::function<double(double, double)>& height_m, SynthMaterial material);

}  // namespace rio10
