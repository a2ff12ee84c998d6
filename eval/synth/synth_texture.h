// Procedural textures of the synthetic world (docs/SYNTHETIC.md), packed into ONE texture atlas
// per mesh (render/mesh.h holds a single texture). The atlas is a grid of square tiles; each
// material has kSynthShadeLevels tiles, the same pattern at decreasing brightness, so that faces
// of a box looking in different directions differ (the renderer does texture lookup only, no
// lighting; the shade is baked per face).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "metrics/base/image.h"

namespace rio10 {

enum class SynthMaterial : int {
  kFloorTiles,
  kFloorWood,
  kWallPaint,
  kWallPaintAccent,
  kCeiling,
  kWoodLight,
  kWoodDark,
  kFabricRed,
  kFabricBlue,
  kFabricGreen,
  kFabricGrey,
  kMetal,
  kPlastic,
  kWindowSky,
  kDoor,
  kBlanket,
  kPillow,
  kLampShade,
  kBooks,
  kRug,
  kPicture0,
  kPicture1,
  kPicture2,
  kPicture3,
  kPicture4,
  kPicture5,
  kCount
};
inline constexpr int kSynthMaterialCount = static_cast<int>(SynthMaterial::kCount);
inline constexpr int kSynthShadeLevels = 4;  // 0 = lit from above (brightest) ... 3 = darkest
inline constexpr int kSynthTilePx = 128;
inline constexpr int kSynthAtlasColumns = 16;

struct SynthAtlas {
  ColorImage image;  // kSynthAtlasColumns tiles wide
  // Texture coordinates (OBJ convention: u right, v up, both in [0, 1] over the whole atlas)
  // of the point (s, t) in [0, 1]^2 of a material's tile, s right, t up. A margin of 2 px is
  // kept from the tile border so bilinear lookups never bleed into the neighbouring tile.
  Eigen::Vector2f Uv(SynthMaterial material, int shade, double s, double t) const;
  // The material's mean colour (for per-vertex colours in labels.ply).
  Rgb8 MeanColor(SynthMaterial material) const;
};

// Deterministic for a seed: the palette (wall, fabric colours, pictures) varies with it.
SynthAtlas MakeSynthAtlas(std::uint64_t seed);

}  // namespace rio10
