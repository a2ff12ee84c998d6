#include "eval/synth/synth_furniture.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace rio10 {

SynthObject MakeSynthObject(std::string label, int global_id, ObjectSymmetry symmetry,
                            SynthSurface surface) {
  SynthObject object;
  object.label = std::move(label);
  object.global_id = global_id;
  object.symmetry = symmetry;
  object.local = std::move(surface);
  for (const Eigen::Vector3d& v : object.local.vertices) object.local_box.extend(v);
  return object;
}

SynthObject MakeTable(const SynthAtlas& atlas, SynthRng& rng) {
  const double length = rng.Uniform(1.2, 1.6), width = rng.Uniform(0.7, 0.9), height = 0.75;
  const SynthMaterial wood =
      rng.Bernoulli(0.5) ? SynthMaterial::kWoodLight : SynthMaterial::kWoodDark;
  SynthSurface s;
  AddBox(s, atlas, {0, 0, height - 0.02}, {length, width, 0.04}, wood, 0.5);
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      AddBox(s, atlas, {sx * (length / 2 - 0.06), sy * (width / 2 - 0.06), (height - 0.04) / 2},
             {0.05, 0.05, height - 0.04}, wood, 0.5);
    }
  }
  return MakeSynthObject("table", kNyuTable, ObjectSymmetry::kTwoFold, std::move(s));
}

SynthObject MakeChair(const SynthAtlas& atlas, SynthRng& rng) {
  const SynthMaterial seat =
      rng.Bernoulli(0.5) ? SynthMaterial::kFabricRed : SynthMaterial::kFabricBlue;
  SynthSurface s;
  AddBox(s, atlas, {0, 0, 0.45}, {0.45, 0.45, 0.05}, seat, 0.25);
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      AddBox(s, atlas, {sx * 0.19, sy * 0.19, 0.2125}, {0.04, 0.04, 0.425},
             SynthMaterial::kWoodDark, 0.5);
    }
  }
  AddBox(s, atlas, {0, -0.205, 0.7}, {0.45, 0.04, 0.45}, seat, 0.25);
  return MakeSynthObject("chair", kNyuChair, ObjectSymmetry::kNone, std::move(s));
}

SynthBed MakeBed(const SynthAtlas& atlas, SynthRng& rng) {
  SynthBed b;
  b.width_m = rng.Uniform(1.4, 1.6);
  b.length_m = 2.0;
  b.top_z_m = 0.5;
  SynthSurface s;
  AddBox(s, atlas, {0, 0, 0.15}, {b.width_m, b.length_m, 0.3}, SynthMaterial::kWoodDark, 0.5);
  AddBox(s, atlas, {0, 0.0, 0.4}, {b.width_m - 0.04, b.length_m - 0.04, 0.2},
         SynthMaterial::kFabricGrey, 0.4);
  AddBox(s, atlas, {0, -b.length_m / 2 + 0.03, 0.5}, {b.width_m, 0.06, 1.0},
         SynthMaterial::kWoodDark, 0.5);
  b.bed = MakeSynthObject("bed", kNyuBed, ObjectSymmetry::kNone, std::move(s));
  return b;
}

SynthObject MakePillow(const SynthAtlas& atlas) {
  SynthSurface s;
  AddBox(s, atlas, {0, 0, 0.06}, {0.5, 0.35, 0.12}, SynthMaterial::kPillow, 0.0);
  return MakeSynthObject("pillow", kNyuPillow, ObjectSymmetry::kTwoFold, std::move(s));
}

SynthSofa MakeSofa(const SynthAtlas& atlas, SynthRng& rng) {
  const double length = rng.Uniform(1.8, 2.2), depth = 0.9;
  const SynthMaterial fabric =
      rng.Bernoulli(0.5) ? SynthMaterial::kFabricGreen : SynthMaterial::kFabricBlue;
  SynthSurface s;
  AddBox(s, atlas, {0, 0.1, 0.21}, {length - 0.3, depth - 0.2, 0.42}, fabric, 0.4);  // seat
  AddBox(s, atlas, {0, -depth / 2 + 0.1, 0.45}, {length, 0.2, 0.9}, fabric, 0.4);    // back
  for (const double sx : {-1.0, 1.0}) {
    AddBox(s, atlas, {sx * (length / 2 - 0.075), 0.1, 0.3}, {0.15, depth - 0.2, 0.6}, fabric, 0.4);
  }
  return {MakeSynthObject("sofa", kNyuSofa, ObjectSymmetry::kNone, std::move(s)), depth - 0.2};
}

namespace {

// Two metal handles at x = -x_m and +x_m on a front at y_m.
void AddHandlePair(SynthSurface& s, const SynthAtlas& atlas, double x_m, double y_m, double z_m,
                   const Eigen::Vector3d& size_m) {
  for (const double sx : {-1.0, 1.0}) {
    AddBox(s, atlas, {sx * x_m, y_m, z_m}, size_m, SynthMaterial::kMetal, 0.0);
  }
}

}  // namespace

SynthObject MakeCabinet(const SynthAtlas& atlas, SynthRng& rng) {
  const double width = rng.Uniform(0.8, 1.2), depth = 0.45, height = rng.Uniform(0.8, 1.0);
  SynthSurface s;
  AddBox(s, atlas, {0, 0, height / 2}, {width, depth, height}, SynthMaterial::kWoodLight, 0.5);
  AddHandlePair(s, atlas, 0.08, depth / 2 + 0.01, height * 0.6, {0.03, 0.02, 0.15});
  return MakeSynthObject("cabinet", kNyuCabinet, ObjectSymmetry::kNone, std::move(s));
}

SynthObject MakeWardrobe(const SynthAtlas& atlas, SynthRng& rng) {
  const double width = rng.Uniform(1.0, 1.2), depth = 0.55, height = rng.Uniform(1.9, 2.0);
  const SynthMaterial wood =
      rng.Bernoulli(0.5) ? SynthMaterial::kWoodLight : SynthMaterial::kWoodDark;
  SynthSurface s;
  AddBox(s, atlas, {0, 0, height / 2}, {width, depth, height}, wood, 0.5);
  AddBox(s, atlas, {0, depth / 2 + 0.005, height / 2}, {0.015, 0.01, height - 0.1},
         SynthMaterial::kWoodDark, 0.0);  // the gap between the doors
  AddHandlePair(s, atlas, 0.06, depth / 2 + 0.015, height * 0.55, {0.025, 0.03, 0.25});
  return MakeSynthObject("wardrobe", kNyuOtherFurniture, ObjectSymmetry::kNone, std::move(s));
}

SynthObject MakeShelf(const SynthAtlas& atlas, SynthRng& rng) {
  const double width = rng.Uniform(0.8, 1.0), depth = 0.35, height = rng.Uniform(1.6, 1.9);
  const int boards = 5;
  SynthSurface s;
  for (const double sx : {-1.0, 1.0}) {
    AddBox(s, atlas, {sx * (width / 2 - 0.01), 0, height / 2}, {0.02, depth, height},
           SynthMaterial::kWoodDark, 0.5);
  }
  AddBox(s, atlas, {0, -depth / 2 + 0.01, height / 2}, {width - 0.04, 0.02, height},
         SynthMaterial::kWoodDark, 0.5);
  for (int i = 0; i < boards; ++i) {
    const double z = 0.02 + i * (height - 0.04) / (boards - 1);
    AddBox(s, atlas, {0, 0.01, z}, {width - 0.04, depth - 0.02, 0.02}, SynthMaterial::kWoodDark,
           0.5);
    if (i + 1 < boards) {
      const double fill = rng.Uniform(0.4, 0.95) * (width - 0.06);
      const double book_h = rng.Uniform(0.2, 0.28);
      AddBox(s, atlas, {-(width - 0.06) / 2 + fill / 2, 0.0, z + 0.01 + book_h / 2},
             {fill, depth - 0.06, book_h}, SynthMaterial::kBooks, 0.3);
    }
  }
  return MakeSynthObject("shelf", kNyuShelves, ObjectSymmetry::kNone, std::move(s));
}

SynthObject MakeBin(const SynthAtlas& atlas) {
  SynthSurface s;
  AddCylinder(s, atlas, {0, 0, 0}, 0.15, 0.35, 20, SynthMaterial::kPlastic, 0.3);
  return MakeSynthObject("trash can", kNyuOtherProp, ObjectSymmetry::kRotational, std::move(s));
}

SynthObject MakeLamp(const SynthAtlas& atlas) {
  SynthSurface s;
  AddCylinder(s, atlas, {0, 0, 0}, 0.08, 0.03, 16, SynthMaterial::kMetal, 0.0);
  AddCylinder(s, atlas, {0, 0, 0.03}, 0.012, 0.35, 8, SynthMaterial::kMetal, 0.0);
  AddCylinder(s, atlas, {0, 0, 0.3}, 0.13, 0.2, 20, SynthMaterial::kLampShade, 0.0);
  return MakeSynthObject("lamp", kNyuLamp, ObjectSymmetry::kRotational, std::move(s));
}

SynthObject MakeBox(const SynthAtlas& atlas, double edge_m) {
  SynthSurface s;
  AddBox(s, atlas, {0, 0, edge_m / 2}, Eigen::Vector3d::Constant(edge_m), SynthMaterial::kWoodLight,
         0.0);
  return MakeSynthObject("box", kNyuBox, ObjectSymmetry::kFourFold, std::move(s));
}

SynthObject MakeRug(const SynthAtlas& atlas, SynthRng& rng) {
  SynthSurface s;
  const double length = rng.Uniform(1.6, 2.2), width = rng.Uniform(1.2, 1.6);
  AddBox(s, atlas, {0, 0, 0.005}, {length, width, 0.01}, SynthMaterial::kRug, 0.0);
  return MakeSynthObject("rug", kNyuFloorMat, ObjectSymmetry::kTwoFold, std::move(s));
}

SynthObject MakeWallItem(const SynthAtlas& atlas, std::string label, int global_id, double width_m,
                         double height_m, double thickness_m, SynthMaterial material) {
  SynthSurface s;
  AddBox(s, atlas, {0, 0, height_m / 2}, {width_m, thickness_m, height_m}, material, 0.0);
  return MakeSynthObject(std::move(label), global_id, ObjectSymmetry::kNone, std::move(s));
}

SynthObject MakeFloorSlab(const SynthAtlas& atlas, SynthRng& rng, double size_x_m,
                          double size_y_m) {
  SynthSurface s;
  const SynthMaterial floor =
      rng.Bernoulli(0.5) ? SynthMaterial::kFloorTiles : SynthMaterial::kFloorWood;
  AddBox(s, atlas, {0, 0, -0.05}, {size_x_m + 0.2, size_y_m + 0.2, 0.1}, floor, 0.6);
  return MakeSynthObject("floor", kNyuFloor, ObjectSymmetry::kNone, std::move(s));
}

SynthObject MakeCeilingSlab(const SynthAtlas& atlas, double size_x_m, double size_y_m) {
  SynthSurface s;
  AddBox(s, atlas, {0, 0, 0.05}, {size_x_m + 0.2, size_y_m + 0.2, 0.1}, SynthMaterial::kCeiling,
         0.8);
  return MakeSynthObject("ceiling", kNyuCeiling, ObjectSymmetry::kNone, std::move(s));
}

SynthObject MakeWallSlab(const SynthAtlas& atlas, double length_m, double height_m, bool accent) {
  SynthSurface s;
  const SynthMaterial paint = accent ? SynthMaterial::kWallPaintAccent : SynthMaterial::kWallPaint;
  AddBox(s, atlas, {0, -0.05, height_m / 2}, {length_m, 0.1, height_m}, paint, 1.0);
  return MakeSynthObject("wall", kNyuWall, ObjectSymmetry::kNone, std::move(s));
}

SynthSurface MakeBlanketSurface(const SynthAtlas& atlas, const Eigen::Vector2d& size_m,
                                std::uint64_t deformation_seed) {
  SynthRng rng(deformation_seed);
  struct Wave {
    double kx, ky, phase, amplitude;
  };
  std::vector<Wave> waves;
  for (int i = 0; i < 5; ++i) {
    const double angle = rng.Uniform(0, std::numbers::pi);
    const double wavelength = rng.Uniform(0.25, 0.7);
    waves.push_back({std::cos(angle) * 2 * std::numbers::pi / wavelength,
                     std::sin(angle) * 2 * std::numbers::pi / wavelength,
                     rng.Uniform(0, 2 * std::numbers::pi), rng.Uniform(0.008, 0.025)});
  }
  const double hx = size_m.x() / 2, hy = size_m.y() / 2;
  SynthSurface s;
  AddHeightSheet(
      s, atlas, -hx, -hy, size_m.x(), size_m.y(), 24, 30,
      [&](double x, double y) {
        double z = 0.06;  // the wrinkles stay above the mattress (amplitudes sum < 0.06)
        for (const Wave& w : waves) z += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
        return std::max(0.005, z);
      },
      SynthMaterial::kBlanket);
  return s;
}

}  // namespace rio10
