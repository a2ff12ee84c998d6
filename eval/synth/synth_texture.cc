#include "eval/synth/synth_texture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "eval/synth/synth_random.h"

namespace rio10 {
namespace {

constexpr int kTilesPerMaterial = kSynthShadeLevels;
constexpr int kTileCount = kSynthMaterialCount * kTilesPerMaterial;
constexpr int kAtlasRows = (kTileCount + kSynthAtlasColumns - 1) / kSynthAtlasColumns;
constexpr double kShadeGain[kSynthShadeLevels] = {1.0, 0.86, 0.74, 0.6};

struct Color {
  double r = 0, g = 0, b = 0;
};
Color operator*(Color c, double s) { return {c.r * s, c.g * s, c.b * s}; }
Color operator+(Color a, Color b) { return {a.r + b.r, a.g + b.g, a.b + b.b}; }
Color Mix(Color a, Color b, double t) { return a * (1 - t) + b * t; }

std::uint64_t Hash(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Value noise on a lattice of `period` cells per tile, wrapped so that the tile repeats
// seamlessly (large surfaces repeat the tile per cell of geometry).
class TileNoise {
 public:
  explicit TileNoise(std::uint64_t seed) : seed_(seed) {}
  double Lattice(int ix, int iy, int period, int octave) const {
    ix = ((ix % period) + period) % period;
    iy = ((iy % period) + period) % period;
    const std::uint64_t h = Hash(seed_ ^ Hash(static_cast<std::uint64_t>(ix) * 73856093u ^
                                              static_cast<std::uint64_t>(iy) * 19349663u ^
                                              static_cast<std::uint64_t>(octave) * 83492791u));
    return static_cast<double>(h >> 11) * 0x1.0p-53;
  }
  // s, t in [0, 1): smooth value noise with `period` lattice cells across the tile.
  double Value(double s, double t, int period, int octave = 0) const {
    const double x = s * period, y = t * period;
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    const double fx = x - ix, fy = y - iy;
    const double ux = fx * fx * (3 - 2 * fx), uy = fy * fy * (3 - 2 * fy);
    const double a = Lattice(ix, iy, period, octave), b = Lattice(ix + 1, iy, period, octave);
    const double c = Lattice(ix, iy + 1, period, octave),
                 d = Lattice(ix + 1, iy + 1, period, octave);
    return (a * (1 - ux) + b * ux) * (1 - uy) + (c * (1 - ux) + d * ux) * uy;
  }
  // Fractal sum of octaves, in [0, 1].
  double Fbm(double s, double t, int base_period, int octaves) const {
    double sum = 0, norm = 0, amplitude = 1;
    int period = base_period;
    for (int o = 0; o < octaves; ++o) {
      sum += amplitude * Value(s, t, period, o);
      norm += amplitude;
      amplitude *= 0.5;
      period *= 2;
    }
    return sum / norm;
  }

 private:
  std::uint64_t seed_;
};

Color RandomColor(SynthRng& rng, double lo, double hi) {
  return {rng.Uniform(lo, hi), rng.Uniform(lo, hi), rng.Uniform(lo, hi)};
}

struct Palette {
  Color wall, wall_accent, fabric_red, fabric_blue, fabric_green, fabric_grey, blanket, pillow,
      wood_light, wood_dark, floor_tile, plastic;
};

// A procedural painting: overlapping discs, bars and a gradient background.
struct Picture {
  Color background_top, background_bottom;
  struct Shape {
    int kind;  // 0 disc, 1 bar
    double x, y, r, angle;
    Color color;
  };
  std::vector<Shape> shapes;
};

Picture MakePicture(SynthRng& rng) {
  Picture p;
  p.background_top = RandomColor(rng, 0.1, 0.95);
  p.background_bottom = RandomColor(rng, 0.1, 0.95);
  const int n = rng.UniformInt(6, 12);
  for (int i = 0; i < n; ++i) {
    p.shapes.push_back({rng.UniformInt(0, 1), rng.Uniform(0.1, 0.9), rng.Uniform(0.1, 0.9),
                        rng.Uniform(0.05, 0.25), rng.Uniform(0, std::numbers::pi),
                        RandomColor(rng, 0.0, 1.0)});
  }
  return p;
}

Color PictureColor(const Picture& p, double s, double t) {
  Color c = Mix(p.background_bottom, p.background_top, t);
  for (const Picture::Shape& shape : p.shapes) {
    const double dx = s - shape.x, dy = t - shape.y;
    bool inside = false;
    if (shape.kind == 0) {
      inside = dx * dx + dy * dy < shape.r * shape.r;
    } else {
      const double along = dx * std::cos(shape.angle) + dy * std::sin(shape.angle);
      const double across = -dx * std::sin(shape.angle) + dy * std::cos(shape.angle);
      inside = std::abs(along) < shape.r * 1.5 && std::abs(across) < shape.r * 0.25;
    }
    if (inside) c = shape.color;
  }
  // A dark frame.
  if (s < 0.04 || s > 0.96 || t < 0.04 || t > 0.96) c = {0.12, 0.09, 0.06};
  return c;
}

Color Fabric(const TileNoise& noise, Color base, double s, double t, int weave) {
  const double warp = 0.5 + 0.5 * std::sin(2 * std::numbers::pi * weave * s);
  const double weft = 0.5 + 0.5 * std::sin(2 * std::numbers::pi * weave * t);
  const double n = noise.Fbm(s, t, 4, 4);
  return base * (0.7 + 0.15 * warp * weft + 0.3 * n);
}

Color Wood(const TileNoise& noise, Color base, double s, double t) {
  const double grain = noise.Fbm(s, t, 2, 4);
  const double rings = 0.5 + 0.5 * std::sin(2 * std::numbers::pi * (6 * s + 3 * grain));
  const double streak = noise.Value(s, t * 0.0 + 0.5, 32, 7);
  return base * (0.7 + 0.2 * rings + 0.15 * streak + 0.1 * grain);
}

// 2 x 2 tiles per texture tile with grout, each tile its own shade.
Color FloorTiles(const Palette& pal, const TileNoise& noise, double s, double t) {
  const int tx = static_cast<int>(s * 2), ty = static_cast<int>(t * 2);
  const double fs = s * 2 - tx, ft = t * 2 - ty;
  if (fs < 0.03 || fs > 0.97 || ft < 0.03 || ft > 0.97) return {0.35, 0.33, 0.3};
  const double jitter = noise.Lattice(tx, ty, 2, 9);
  return pal.floor_tile * (0.8 + 0.25 * jitter + 0.2 * noise.Fbm(s, t, 8, 3));
}

// Four planks per texture tile with dark joints, each plank its own shade.
Color FloorPlanks(const Palette& pal, const TileNoise& noise, double s, double t) {
  const int plank = static_cast<int>(t * 4);
  const double ft = t * 4 - plank;
  if (ft < 0.03) return pal.wood_dark * 0.5;
  const double jitter = noise.Lattice(plank, 0, 4, 11);
  return Wood(noise, pal.wood_light * (0.8 + 0.3 * jitter), s, t * 4);
}

// Smooth paint with a faint grain (roller texture): plain, but not perfectly flat.
Color WallPaint(const Palette& pal, const TileNoise& noise, double s, double t) {
  const double grain = noise.Lattice(static_cast<int>(s * kSynthTilePx),
                                     static_cast<int>(t * kSynthTilePx), kSynthTilePx, 13);
  return pal.wall * (0.75 + 0.15 * noise.Fbm(s, t, 4, 5) + 0.25 * grain);
}

Color StripedPaint(const Palette& pal, const TileNoise& noise, double s, double t) {
  const double stripes = std::fmod(s * 8, 1.0) < 0.5 ? 1.0 : 0.85;
  return pal.wall_accent * (stripes * (0.85 + 0.15 * noise.Fbm(s, t, 4, 4)));
}

Color BrushedMetal(const TileNoise& noise, double s, double t) {
  const double brushed = noise.Value(s * 0.05, t, 64, 3);
  return Color{0.6, 0.62, 0.65} * (0.75 + 0.3 * brushed);
}

Color WindowSky(const TileNoise& noise, double s, double t) {
  if (s < 0.05 || s > 0.95 || t < 0.05 || t > 0.95 || std::abs(s - 0.5) < 0.02 ||
      std::abs(t - 0.5) < 0.02) {
    return {0.9, 0.9, 0.88};  // frame and cross bars
  }
  const double cloud = noise.Fbm(s, t, 3, 5);
  return Mix(Color{0.35, 0.55, 0.9}, Color{0.97, 0.97, 0.97},
             std::clamp(cloud * 1.6 - 0.5, 0.0, 1.0));
}

// A wooden door with two panels.
Color PanelDoor(const Palette& pal, const TileNoise& noise, double s, double t) {
  const bool panel = (s > 0.15 && s < 0.85) && ((t > 0.1 && t < 0.45) || (t > 0.55 && t < 0.9));
  const bool near_panel_border = std::abs(t - 0.275) > 0.145 && std::abs(t - 0.725) > 0.145;
  const bool panel_edge = panel && (s < 0.18 || s > 0.82 || near_panel_border);
  const Color wood = Wood(noise, pal.wood_dark * 1.3, t, s);
  return panel_edge ? wood * 0.6 : (panel ? wood * 0.9 : wood);
}

Color CheckedBlanket(const Palette& pal, const TileNoise& noise, double s, double t) {
  const double checks = (static_cast<int>(s * 6) + static_cast<int>(t * 6)) % 2 ? 1.0 : 0.7;
  return Fabric(noise, pal.blanket * checks, s, t, 20);
}

// Twelve book spines per texture tile, each its own colour, with dark gaps.
Color BookSpines(const TileNoise& noise, double s, double t) {
  const int book = static_cast<int>(s * 12);
  const double jitter = noise.Lattice(book, 0, 12, 5);
  const double jitter2 = noise.Lattice(book, 1, 12, 6);
  const Color c{0.2 + 0.7 * jitter, 0.15 + 0.6 * jitter2, 0.2 + 0.5 * (1 - jitter)};
  const double fs = s * 12 - book;
  return fs < 0.08 ? Color{0.05, 0.05, 0.05} : c * (0.85 + 0.15 * noise.Fbm(s, t, 4, 2));
}

// Concentric square bands of two fabrics.
Color BandedRug(const Palette& pal, const TileNoise& noise, double s, double t) {
  const double d = std::max(std::abs(s - 0.5), std::abs(t - 0.5));
  const int band = static_cast<int>(d * 10);
  const Color c = band % 2 ? pal.fabric_red : pal.fabric_blue * 1.2;
  return Fabric(noise, c, s, t, 28);
}

Color MaterialColor(SynthMaterial material, const Palette& pal, const TileNoise& noise,
                    const std::array<Picture, 6>& pictures, double s, double t) {
  switch (material) {
    case SynthMaterial::kFloorTiles:
      return FloorTiles(pal, noise, s, t);
    case SynthMaterial::kFloorWood:
      return FloorPlanks(pal, noise, s, t);
    case SynthMaterial::kWallPaint:
      return WallPaint(pal, noise, s, t);
    case SynthMaterial::kWallPaintAccent:
      return StripedPaint(pal, noise, s, t);
    case SynthMaterial::kCeiling:
      return Color{0.92, 0.92, 0.9} * (0.9 + 0.1 * noise.Fbm(s, t, 8, 3));
    case SynthMaterial::kWoodLight:
      return Wood(noise, pal.wood_light, s, t);
    case SynthMaterial::kWoodDark:
      return Wood(noise, pal.wood_dark, s, t);
    case SynthMaterial::kFabricRed:
      return Fabric(noise, pal.fabric_red, s, t, 24);
    case SynthMaterial::kFabricBlue:
      return Fabric(noise, pal.fabric_blue, s, t, 24);
    case SynthMaterial::kFabricGreen:
      return Fabric(noise, pal.fabric_green, s, t, 16);
    case SynthMaterial::kFabricGrey:
      return Fabric(noise, pal.fabric_grey, s, t, 32);
    case SynthMaterial::kMetal:
      return BrushedMetal(noise, s, t);
    case SynthMaterial::kPlastic:
      return pal.plastic * (0.85 + 0.15 * noise.Fbm(s, t, 8, 2));
    case SynthMaterial::kWindowSky:
      return WindowSky(noise, s, t);
    case SynthMaterial::kDoor:
      return PanelDoor(pal, noise, s, t);
    case SynthMaterial::kBlanket:
      return CheckedBlanket(pal, noise, s, t);
    case SynthMaterial::kPillow:
      return Fabric(noise, pal.pillow, s, t, 30);
    case SynthMaterial::kLampShade:
      return Color{0.95, 0.88, 0.7} * (0.85 + 0.15 * noise.Fbm(s, t, 8, 3));
    case SynthMaterial::kBooks:
      return BookSpines(noise, s, t);
    case SynthMaterial::kRug:
      return BandedRug(pal, noise, s, t);
    default: {
      const int index = static_cast<int>(material) - static_cast<int>(SynthMaterial::kPicture0);
      return PictureColor(pictures[static_cast<std::size_t>(index)], s, t);
    }
  }
}

std::uint8_t ToByte(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v * 255.0), 0L, 255L));
}

}  // namespace

Eigen::Vector2f SynthAtlas::Uv(SynthMaterial material, int shade, double s, double t) const {
  const int tile = static_cast<int>(material) * kTilesPerMaterial + std::clamp(shade, 0, 3);
  const int col = tile % kSynthAtlasColumns, row = tile / kSynthAtlasColumns;
  constexpr double kMarginPx = 2.0;
  const double px =
      col * kSynthTilePx + kMarginPx + std::clamp(s, 0.0, 1.0) * (kSynthTilePx - 2 * kMarginPx);
  const double py_from_top = row * kSynthTilePx + kMarginPx +
                             (1.0 - std::clamp(t, 0.0, 1.0)) * (kSynthTilePx - 2 * kMarginPx);
  return {static_cast<float>(px / image.width),
          static_cast<float>(1.0 - py_from_top / image.height)};
}

Rgb8 SynthAtlas::MeanColor(SynthMaterial material) const {
  const int tile = static_cast<int>(material) * kTilesPerMaterial;
  const int col0 = (tile % kSynthAtlasColumns) * kSynthTilePx;
  const int row0 = (tile / kSynthAtlasColumns) * kSynthTilePx;
  double r = 0, g = 0, b = 0;
  for (int y = 0; y < kSynthTilePx; ++y) {
    for (int x = 0; x < kSynthTilePx; ++x) {
      const Rgb8 p = image.at(col0 + x, row0 + y);
      r += p.r;
      g += p.g;
      b += p.b;
    }
  }
  const double n = kSynthTilePx * kSynthTilePx;
  return {static_cast<std::uint8_t>(r / n), static_cast<std::uint8_t>(g / n),
          static_cast<std::uint8_t>(b / n)};
}

SynthAtlas MakeSynthAtlas(std::uint64_t seed) {
  SynthRng rng(seed);
  Palette pal;
  pal.wall = RandomColor(rng, 0.7, 0.95);
  pal.wall_accent = RandomColor(rng, 0.35, 0.8);
  pal.fabric_red = Color{rng.Uniform(0.6, 0.9), rng.Uniform(0.1, 0.3), rng.Uniform(0.1, 0.3)};
  pal.fabric_blue = Color{rng.Uniform(0.1, 0.3), rng.Uniform(0.2, 0.4), rng.Uniform(0.6, 0.9)};
  pal.fabric_green = Color{rng.Uniform(0.1, 0.3), rng.Uniform(0.5, 0.8), rng.Uniform(0.2, 0.4)};
  pal.fabric_grey = Color{0.5, 0.5, 0.5} * rng.Uniform(0.6, 1.2);
  pal.blanket = RandomColor(rng, 0.3, 0.9);
  pal.pillow = RandomColor(rng, 0.5, 1.0);
  pal.wood_light = Color{rng.Uniform(0.7, 0.85), rng.Uniform(0.5, 0.65), rng.Uniform(0.3, 0.4)};
  pal.wood_dark = Color{rng.Uniform(0.35, 0.45), rng.Uniform(0.2, 0.28), rng.Uniform(0.1, 0.16)};
  pal.floor_tile = RandomColor(rng, 0.5, 0.85);
  pal.plastic = RandomColor(rng, 0.2, 0.9);
  std::array<Picture, 6> pictures;
  for (Picture& p : pictures) p = MakePicture(rng);
  const TileNoise noise(rng.Bits());

  SynthAtlas atlas;
  atlas.image = ColorImage(kSynthAtlasColumns * kSynthTilePx, kAtlasRows * kSynthTilePx);
  for (int m = 0; m < kSynthMaterialCount; ++m) {
    const auto material = static_cast<SynthMaterial>(m);
    for (int y = 0; y < kSynthTilePx; ++y) {
      for (int x = 0; x < kSynthTilePx; ++x) {
        const double s = (x + 0.5) / kSynthTilePx, t = 1.0 - (y + 0.5) / kSynthTilePx;
        const Color c = MaterialColor(material, pal, noise, pictures, s, t);
        for (int shade = 0; shade < kSynthShadeLevels; ++shade) {
          const int tile = m * kTilesPerMaterial + shade;
          const int col0 = (tile % kSynthAtlasColumns) * kSynthTilePx;
          const int row0 = (tile / kSynthAtlasColumns) * kSynthTilePx;
          const Color shaded = c * kShadeGain[shade];
          atlas.image.at(col0 + x, row0 + y) = {ToByte(shaded.r), ToByte(shaded.g),
                                                ToByte(shaded.b)};
        }
      }
    }
  }
  return atlas;
}

}  // namespace rio10
