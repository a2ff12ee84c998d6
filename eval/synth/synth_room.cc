#include "eval/synth/synth_room.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>

#include "eval/synth/synth_random.h"

namespace rio10 {
namespace {

constexpr double kPi = std::numbers::pi;

// NYU40 ids of the labels used (the global class ids of every output).
constexpr int kNyuWall = 1, kNyuFloor = 2, kNyuCabinet = 3, kNyuBed = 4, kNyuChair = 5,
              kNyuSofa = 6, kNyuTable = 7, kNyuDoor = 8, kNyuWindow = 9, kNyuPicture = 11,
              kNyuShelves = 15, kNyuPillow = 18, kNyuFloorMat = 20, kNyuCeiling = 22, kNyuBox = 29,
              kNyuLamp = 35, kNyuOtherFurniture = 39, kNyuOtherProp = 40;

SynthObject MakeObject(std::string label, int global_id, ObjectSymmetry symmetry,
                       SynthSurface surface) {
  SynthObject object;
  object.label = std::move(label);
  object.global_id = global_id;
  object.symmetry = symmetry;
  object.local = std::move(surface);
  for (const Eigen::Vector3d& v : object.local.vertices) object.local_box.extend(v);
  return object;
}

SynthObject Table(const SynthAtlas& atlas, SynthRng& rng) {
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
  return MakeObject("table", kNyuTable, ObjectSymmetry::kTwoFold, std::move(s));
}

SynthObject Chair(const SynthAtlas& atlas, SynthRng& rng) {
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
  return MakeObject("chair", kNyuChair, ObjectSymmetry::kNone, std::move(s));
}

struct BedParts {
  SynthObject bed;
  double width = 0, length = 0, top_z = 0;
};

BedParts Bed(const SynthAtlas& atlas, SynthRng& rng) {
  BedParts b;
  b.width = rng.Uniform(1.4, 1.6);
  b.length = 2.0;
  b.top_z = 0.5;
  SynthSurface s;
  AddBox(s, atlas, {0, 0, 0.15}, {b.width, b.length, 0.3}, SynthMaterial::kWoodDark, 0.5);
  AddBox(s, atlas, {0, 0.0, 0.4}, {b.width - 0.04, b.length - 0.04, 0.2},
         SynthMaterial::kFabricGrey, 0.4);
  AddBox(s, atlas, {0, -b.length / 2 + 0.03, 0.5}, {b.width, 0.06, 1.0}, SynthMaterial::kWoodDark,
         0.5);
  b.bed = MakeObject("bed", kNyuBed, ObjectSymmetry::kNone, std::move(s));
  return b;
}

SynthObject Pillow(const SynthAtlas& atlas) {
  SynthSurface s;
  AddBox(s, atlas, {0, 0, 0.06}, {0.5, 0.35, 0.12}, SynthMaterial::kPillow, 0.0);
  return MakeObject("pillow", kNyuPillow, ObjectSymmetry::kTwoFold, std::move(s));
}

SynthObject Sofa(const SynthAtlas& atlas, SynthRng& rng, double* seat_depth) {
  const double length = rng.Uniform(1.8, 2.2), depth = 0.9;
  const SynthMaterial fabric =
      rng.Bernoulli(0.5) ? SynthMaterial::kFabricGreen : SynthMaterial::kFabricBlue;
  SynthSurface s;
  AddBox(s, atlas, {0, 0.1, 0.21}, {length - 0.3, depth - 0.2, 0.42}, fabric, 0.4);  // seat
  AddBox(s, atlas, {0, -depth / 2 + 0.1, 0.45}, {length, 0.2, 0.9}, fabric, 0.4);    // back
  for (const double sx : {-1.0, 1.0}) {
    AddBox(s, atlas, {sx * (length / 2 - 0.075), 0.1, 0.3}, {0.15, depth - 0.2, 0.6}, fabric, 0.4);
  }
  *seat_depth = depth - 0.2;
  return MakeObject("sofa", kNyuSofa, ObjectSymmetry::kNone, std::move(s));
}

SynthObject Cabinet(const SynthAtlas& atlas, SynthRng& rng) {
  const double width = rng.Uniform(0.8, 1.2), depth = 0.45, height = rng.Uniform(0.8, 1.0);
  SynthSurface s;
  AddBox(s, atlas, {0, 0, height / 2}, {width, depth, height}, SynthMaterial::kWoodLight, 0.5);
  for (const double sx : {-1.0, 1.0}) {
    AddBox(s, atlas, {sx * 0.08, depth / 2 + 0.01, height * 0.6}, {0.03, 0.02, 0.15},
           SynthMaterial::kMetal, 0.0);
  }
  return MakeObject("cabinet", kNyuCabinet, ObjectSymmetry::kNone, std::move(s));
}

// A tall wardrobe with two doors (the object of the large change in re-scans).
SynthObject Wardrobe(const SynthAtlas& atlas, SynthRng& rng) {
  const double width = rng.Uniform(1.0, 1.2), depth = 0.55, height = rng.Uniform(1.9, 2.0);
  const SynthMaterial wood =
      rng.Bernoulli(0.5) ? SynthMaterial::kWoodLight : SynthMaterial::kWoodDark;
  SynthSurface s;
  AddBox(s, atlas, {0, 0, height / 2}, {width, depth, height}, wood, 0.5);
  AddBox(s, atlas, {0, depth / 2 + 0.005, height / 2}, {0.015, 0.01, height - 0.1},
         SynthMaterial::kWoodDark, 0.0);  // the gap between the doors
  for (const double sx : {-1.0, 1.0}) {
    AddBox(s, atlas, {sx * 0.06, depth / 2 + 0.015, height * 0.55}, {0.025, 0.03, 0.25},
           SynthMaterial::kMetal, 0.0);
  }
  return MakeObject("wardrobe", kNyuOtherFurniture, ObjectSymmetry::kNone, std::move(s));
}

SynthObject Shelf(const SynthAtlas& atlas, SynthRng& rng) {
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
  return MakeObject("shelf", kNyuShelves, ObjectSymmetry::kNone, std::move(s));
}

SynthObject Bin(const SynthAtlas& atlas) {
  SynthSurface s;
  AddCylinder(s, atlas, {0, 0, 0}, 0.15, 0.35, 20, SynthMaterial::kPlastic, 0.3);
  return MakeObject("trash can", kNyuOtherProp, ObjectSymmetry::kRotational, std::move(s));
}

SynthObject Lamp(const SynthAtlas& atlas) {
  SynthSurface s;
  AddCylinder(s, atlas, {0, 0, 0}, 0.08, 0.03, 16, SynthMaterial::kMetal, 0.0);
  AddCylinder(s, atlas, {0, 0, 0.03}, 0.012, 0.35, 8, SynthMaterial::kMetal, 0.0);
  AddCylinder(s, atlas, {0, 0, 0.3}, 0.13, 0.2, 20, SynthMaterial::kLampShade, 0.0);
  return MakeObject("lamp", kNyuLamp, ObjectSymmetry::kRotational, std::move(s));
}

SynthObject Box(const SynthAtlas& atlas, double edge_m) {
  SynthSurface s;
  AddBox(s, atlas, {0, 0, edge_m / 2}, Eigen::Vector3d::Constant(edge_m), SynthMaterial::kWoodLight,
         0.0);
  return MakeObject("box", kNyuBox, ObjectSymmetry::kFourFold, std::move(s));
}

SynthObject Rug(const SynthAtlas& atlas, SynthRng& rng) {
  SynthSurface s;
  const double length = rng.Uniform(1.6, 2.2), width = rng.Uniform(1.2, 1.6);
  AddBox(s, atlas, {0, 0, 0.005}, {length, width, 0.01}, SynthMaterial::kRug, 0.0);
  return MakeObject("rug", kNyuFloorMat, ObjectSymmetry::kTwoFold, std::move(s));
}

// Wall-mounted flat items (door, window, picture): thin in local y, front facing +y.
SynthObject WallItem(const SynthAtlas& atlas, std::string label, int global_id, double width,
                     double height, double thickness, SynthMaterial material) {
  SynthSurface s;
  AddBox(s, atlas, {0, 0, height / 2}, {width, thickness, height}, material, 0.0);
  return MakeObject(std::move(label), global_id, ObjectSymmetry::kNone, std::move(s));
}

// Walls are numbered 0: y = 0, 1: x = size_x, 2: y = size_y, 3: x = 0. An object with its back
// to wall w faces into the room; `along` runs along the wall, `off` away from it.
Eigen::Isometry3d AgainstWall(int wall, double along, double off, double z, double sx, double sy) {
  switch (wall) {
    case 0:
      return PlaceOnFloor(along, off, z, 0.0);
    case 1:
      return PlaceOnFloor(sx - off, along, z, kPi / 2);
    case 2:
      return PlaceOnFloor(sx - along, sy - off, z, kPi);
    default:
      return PlaceOnFloor(off, sy - along, z, -kPi / 2);
  }
}
double WallLength(int wall, double sx, double sy) { return wall % 2 == 0 ? sx : sy; }

class Placer {
 public:
  explicit Placer(SynthRoom& room) : room_(room) {}

  bool InsideRoom(const Eigen::AlignedBox2d& box) const { return rio10::InsideRoom(room_, box); }
  bool ClearOfWalk(const SynthObject& object, const Eigen::Isometry3d& pose,
                   double margin_m) const {
    return rio10::ClearOfWalk(room_, object, pose, margin_m);
  }
  // Free of the furniture placed so far and, unless `flat` (the rug lying on the floor, a
  // corridor), of the view spots' corridors.
  bool FreeOnFloor(const Eigen::AlignedBox2d& box, bool flat = false) const {
    for (const Eigen::AlignedBox2d& other : floor_boxes_) {
      if (other.intersects(box)) return false;
    }
    return flat || rio10::ClearOfViewSpots(room_, box);
  }
  void Reserve(const Eigen::AlignedBox2d& box) { floor_boxes_.push_back(box); }
  bool FreeOnWall(int wall, double lo, double hi) {
    for (const auto& [w, a, b] : wall_intervals_) {
      if (w == wall && lo < b && a < hi) return false;
    }
    return true;
  }
  void ReserveWall(int wall, double lo, double hi) { wall_intervals_.push_back({wall, lo, hi}); }

  int Add(SynthObject object) {
    object.instance_id = static_cast<int>(room_.objects.size()) + 1;
    room_.objects.push_back(std::move(object));
    return room_.objects.back().instance_id;
  }

  // Tries random spots with the object's back to a wall; true and the pose on success.
  std::optional<Eigen::Isometry3d> AgainstAnyWall(SynthRng& rng, const SynthObject& object,
                                                  double off_from_wall_m) {
    const double half_x = std::max(-object.local_box.min().x(), object.local_box.max().x());
    const double back = -object.local_box.min().y();
    for (int attempt = 0; attempt < 200; ++attempt) {
      const int wall = rng.UniformInt(0, 3);
      const double length = WallLength(wall, room_.size_x_m, room_.size_y_m);
      if (length < 2 * half_x + 0.2) continue;
      const double along = rng.Uniform(half_x + 0.1, length - half_x - 0.1);
      const Eigen::Isometry3d pose =
          AgainstWall(wall, along, back + off_from_wall_m, 0.0, room_.size_x_m, room_.size_y_m);
      const Eigen::AlignedBox2d box = Footprint(object, pose);
      if (InsideRoom(box) && FreeOnFloor(box) && ClearOfWalk(object, pose, 0.35)) return pose;
    }
    return std::nullopt;
  }
  std::optional<Eigen::Isometry3d> AnywhereOnFloor(SynthRng& rng, const SynthObject& object,
                                                   double walk_margin_m, bool any_yaw) {
    for (int attempt = 0; attempt < 300; ++attempt) {
      const double yaw = any_yaw ? rng.Uniform(-kPi, kPi) : kPi / 2 * rng.UniformInt(0, 3);
      const Eigen::Isometry3d pose = PlaceOnFloor(rng.Uniform(0.2, room_.size_x_m - 0.2),
                                                  rng.Uniform(0.2, room_.size_y_m - 0.2), 0.0, yaw);
      const Eigen::AlignedBox2d box = Footprint(object, pose);
      if (InsideRoom(box) && FreeOnFloor(box) && ClearOfWalk(object, pose, walk_margin_m))
        return pose;
    }
    return std::nullopt;
  }

 private:
  struct WallInterval {
    int wall;
    double lo, hi;
  };
  SynthRoom& room_;
  std::vector<Eigen::AlignedBox2d> floor_boxes_;
  std::vector<WallInterval> wall_intervals_;
};

// The support rectangle (world x, y) of a local rectangle of a support object.
Eigen::AlignedBox2d WorldArea(const Eigen::Isometry3d& pose, double x0, double y0, double x1,
                              double y1) {
  Eigen::AlignedBox2d box;
  for (const double x : {x0, x1}) {
    for (const double y : {y0, y1}) box.extend((pose * Eigen::Vector3d(x, y, 0)).head<2>());
  }
  return box;
}

}  // namespace

Eigen::Isometry3d PlaceOnFloor(double x_m, double y_m, double z_m, double yaw_rad) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x_m, y_m, z_m);
  return pose;
}

bool ClearOfViewSpots(const SynthRoom& room, const Eigen::AlignedBox2d& footprint) {
  for (const SynthViewSpot& spot : room.view_spots) {
    if (spot.corridor.intersects(footprint)) return false;
  }
  return true;
}

Eigen::Isometry3d PlaceAgainstWall(const SynthRoom& room, int wall, double along_m, double off_m,
                                   double z_m) {
  return AgainstWall(wall, along_m, off_m, z_m, room.size_x_m, room.size_y_m);
}

double WallLengthM(const SynthRoom& room, int wall) {
  return WallLength(wall, room.size_x_m, room.size_y_m);
}

bool InsideRoom(const SynthRoom& room, const Eigen::AlignedBox2d& box) {
  return box.min().x() > 0.03 && box.min().y() > 0.03 && box.max().x() < room.size_x_m - 0.03 &&
         box.max().y() < room.size_y_m - 0.03;
}

bool ClearOfWalk(const SynthRoom& room, const SynthObject& object,
                 const Eigen::Isometry3d& world_from_object, double margin_m) {
  const Eigen::AlignedBox3d& b = object.local_box;
  for (int i = 0; i <= 6; ++i) {
    for (int j = 0; j <= 6; ++j) {
      const Eigen::Vector3d local(b.min().x() + (b.max().x() - b.min().x()) * i / 6.0,
                                  b.min().y() + (b.max().y() - b.min().y()) * j / 6.0, 0);
      const Eigen::Vector3d w = world_from_object * local;
      const double dx = (w.x() - room.walk_center_m.x()) / (room.walk_radii_m.x() + margin_m);
      const double dy = (w.y() - room.walk_center_m.y()) / (room.walk_radii_m.y() + margin_m);
      if (dx * dx + dy * dy < 1.0) return false;
    }
  }
  return true;
}

Eigen::AlignedBox2d Footprint(const SynthObject& object,
                              const Eigen::Isometry3d& world_from_object) {
  Eigen::AlignedBox2d box;
  const Eigen::AlignedBox3d& b = object.local_box;
  for (int corner = 0; corner < 8; ++corner) {
    box.extend((world_from_object * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)))
                   .head<2>());
  }
  return box;
}

SynthSurface MakeBlanketSurface(const SynthAtlas& atlas, const Eigen::Vector2d& size_m,
                                std::uint64_t deformation_seed) {
  SynthRng rng(deformation_seed);
  struct Wave {
    double kx, ky, phase, amplitude;
  };
  std::vector<Wave> waves;
  for (int i = 0; i < 5; ++i) {
    const double angle = rng.Uniform(0, kPi);
    const double wavelength = rng.Uniform(0.25, 0.7);
    waves.push_back({std::cos(angle) * 2 * kPi / wavelength, std::sin(angle) * 2 * kPi / wavelength,
                     rng.Uniform(0, 2 * kPi), rng.Uniform(0.008, 0.025)});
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

SynthRoom MakeSynthRoom(int scene, std::uint64_t seed) {
  SynthRng rng = SynthRng(seed).Fork(static_cast<std::uint64_t>(scene));
  SynthRoom room;
  room.scene = scene;
  room.atlas = MakeSynthAtlas(rng.Bits());
  room.size_x_m = rng.Uniform(5.8, 7.0);
  room.size_y_m = rng.Uniform(5.0, 6.0);
  room.height_m = rng.Uniform(2.6, 2.9);
  room.walk_center_m = {room.size_x_m / 2, room.size_y_m / 2};
  room.walk_radii_m = {0.17 * room.size_x_m, 0.17 * room.size_y_m};
  const double sx = room.size_x_m, sy = room.size_y_m, h = room.height_m;
  const SynthAtlas& atlas = room.atlas;
  Placer placer(room);

  // Structure: floor, ceiling, four walls (0.1 m thick, outside the room).
  {
    SynthSurface s;
    const SynthMaterial floor =
        rng.Bernoulli(0.5) ? SynthMaterial::kFloorTiles : SynthMaterial::kFloorWood;
    AddBox(s, atlas, {0, 0, -0.05}, {sx + 0.2, sy + 0.2, 0.1}, floor, 0.6);
    SynthObject o = MakeObject("floor", kNyuFloor, ObjectSymmetry::kNone, std::move(s));
    o.world_from_object = PlaceOnFloor(sx / 2, sy / 2, 0, 0);
    o.structure = true;
    placer.Add(std::move(o));
  }
  const int ceiling_id = [&] {
    SynthSurface s;
    AddBox(s, atlas, {0, 0, 0.05}, {sx + 0.2, sy + 0.2, 0.1}, SynthMaterial::kCeiling, 0.8);
    SynthObject o = MakeObject("ceiling", kNyuCeiling, ObjectSymmetry::kNone, std::move(s));
    o.world_from_object = PlaceOnFloor(sx / 2, sy / 2, h, 0);
    o.structure = true;
    return placer.Add(std::move(o));
  }();
  (void)ceiling_id;
  const int accent_wall = rng.UniformInt(0, 3);
  int wall_ids[4];
  for (int wall = 0; wall < 4; ++wall) {
    const double length = WallLength(wall, sx, sy) + 0.2;
    SynthSurface s;
    const SynthMaterial paint =
        wall == accent_wall ? SynthMaterial::kWallPaintAccent : SynthMaterial::kWallPaint;
    AddBox(s, atlas, {0, -0.05, h / 2}, {length, 0.1, h}, paint, 1.0);
    SynthObject o = MakeObject("wall", kNyuWall, ObjectSymmetry::kNone, std::move(s));
    o.world_from_object = AgainstWall(wall, WallLength(wall, sx, sy) / 2, 0.0, 0.0, sx, sy);
    o.structure = true;
    o.support_id = 1;
    o.support = SynthSupport::kStandingOn;
    wall_ids[wall] = placer.Add(std::move(o));
  }
  // Door (with a clear area in front), windows.
  {
    SynthObject door = WallItem(atlas, "door", kNyuDoor, 0.9, 2.05, 0.05, SynthMaterial::kDoor);
    const int wall = rng.UniformInt(0, 3);
    const double along = rng.Uniform(0.8, WallLength(wall, sx, sy) - 0.8);
    door.world_from_object = AgainstWall(wall, along, 0.0, 0.0, sx, sy);
    door.structure = true;
    door.support_id = wall_ids[wall];
    door.support = SynthSupport::kAttachedTo;
    placer.ReserveWall(wall, along - 0.6, along + 0.6);
    placer.Reserve(WorldArea(AgainstWall(wall, along, 0.0, 0.0, sx, sy), -0.6, 0.0, 0.6, 1.0));
    placer.Add(std::move(door));
  }
  // View spots, each on its own wall near the wall's middle (so that a corridor along the
  // wall's normal reaches the walk ellipse), placed before windows and pictures so that those
  // keep off them: the wardrobe (removed or moved far in every re-scan) and a plain stretch
  // of wall (not the accent wall), seen from about 1 m.
  {
    const Eigen::Vector2d radii = room.walk_radii_m, centre = room.walk_center_m;
    auto inside_walk = [&](const Eigen::Vector2d& p) {
      return (p - centre).cwiseQuotient(radii).squaredNorm() < 1.0;
    };
    SynthObject wardrobe = Wardrobe(atlas, rng);
    const double wardrobe_half = wardrobe.local_box.max().x();
    const double wardrobe_depth = wardrobe.local_box.max().y() - wardrobe.local_box.min().y();
    int used_wall = -1;
    for (const SynthViewSpot::Kind kind :
         {SynthViewSpot::Kind::kChange, SynthViewSpot::Kind::kPlainWall}) {
      const bool change = kind == SynthViewSpot::Kind::kChange;
      const double half = change ? wardrobe_half + 0.1 : 0.6;
      for (int attempt = 0; attempt < 100; ++attempt) {
        const int wall = rng.UniformInt(0, 3);
        if (wall == used_wall || (!change && wall == accent_wall)) continue;
        const double length = WallLength(wall, sx, sy);
        const double along_radius = wall % 2 == 0 ? radii.x() : radii.y();
        const double along = length / 2 + rng.Uniform(-0.6, 0.6) * along_radius;
        const double wall_half = change ? half : 0.8;
        if (!placer.FreeOnWall(wall, along - wall_half - 0.1, along + wall_half + 0.1)) continue;
        const Eigen::Isometry3d at_wall = AgainstWall(wall, along, 0.0, 0.0, sx, sy);
        const Eigen::Vector2d base = at_wall.translation().head<2>();
        const Eigen::Vector2d normal = (at_wall.linear() * Eigen::Vector3d::UnitY()).head<2>();
        double reach = 0;  // distance from the wall to the walk ellipse along the normal
        while (reach < 4.0 && !inside_walk(base + reach * normal)) reach += 0.02;
        if (reach >= 4.0) continue;
        SynthViewSpot spot;
        spot.kind = kind;
        spot.wall = wall;
        spot.corridor = WorldArea(at_wall, -half, 0.0, half, reach + 0.05);
        if (!placer.FreeOnFloor(spot.corridor, true)) continue;
        const double camera_z = rng.Uniform(1.4, 1.55);
        const double camera_off =
            change ? wardrobe_depth + 0.05 + rng.Uniform(1.3, 1.5) : rng.Uniform(1.0, 1.2);
        const Eigen::Vector2d camera = base + camera_off * normal;
        spot.camera_m = {camera.x(), camera.y(), camera_z};
        const Eigen::Vector2d entry = base + std::max(reach + 0.25, camera_off) * normal;
        spot.entry_m = {entry.x(), entry.y(), camera_z};
        if (change) {
          spot.target_m = {base.x(), base.y(), 1.05};
          spot.target_m.head<2>() += (0.5 * wardrobe_depth) * normal;
          wardrobe.world_from_object =
              AgainstWall(wall, along, -wardrobe.local_box.min().y() + 0.05, 0.0, sx, sy);
          wardrobe.movable = true;
          wardrobe.relocatable = true;
          wardrobe.support_id = 1;
          wardrobe.support = SynthSupport::kStandingOn;
          placer.Reserve(Footprint(wardrobe, wardrobe.world_from_object));
          placer.Add(std::move(wardrobe));
        } else {
          spot.target_m = {base.x(), base.y(), camera_z + rng.Uniform(-0.1, 0.05)};
        }
        placer.ReserveWall(wall, along - wall_half, along + wall_half);
        room.view_spots.push_back(spot);
        used_wall = wall;
        break;
      }
    }
  }
  const int windows = rng.UniformInt(1, 2);
  for (int i = 0, tries = 0; i < windows && tries < 50; ++tries) {
    const double width = rng.Uniform(1.0, 1.4), height = rng.Uniform(1.0, 1.2);
    const int wall = rng.UniformInt(0, 3);
    const double length = WallLength(wall, sx, sy);
    const double along = rng.Uniform(width / 2 + 0.3, length - width / 2 - 0.3);
    if (!placer.FreeOnWall(wall, along - width / 2 - 0.1, along + width / 2 + 0.1)) continue;
    SynthObject window =
        WallItem(atlas, "window", kNyuWindow, width, height, 0.04, SynthMaterial::kWindowSky);
    window.world_from_object = AgainstWall(wall, along, 0.0, 0.95, sx, sy);
    window.structure = true;
    window.support_id = wall_ids[wall];
    window.support = SynthSupport::kAttachedTo;
    placer.ReserveWall(wall, along - width / 2, along + width / 2);
    placer.Add(std::move(window));
    ++i;
  }
  // Pictures hanging on the walls (one per picture material, some left out).
  for (int p = 0, placed = 0, tries = 0; placed < 4 && tries < 80; ++tries) {
    const double width = rng.Uniform(0.5, 0.9), height = rng.Uniform(0.4, 0.7);
    const int wall = rng.UniformInt(0, 3);
    const double length = WallLength(wall, sx, sy);
    const double along = rng.Uniform(width / 2 + 0.2, length - width / 2 - 0.2);
    if (!placer.FreeOnWall(wall, along - width / 2 - 0.15, along + width / 2 + 0.15)) continue;
    const auto material =
        static_cast<SynthMaterial>(static_cast<int>(SynthMaterial::kPicture0) + p);
    SynthObject picture = WallItem(atlas, "picture", kNyuPicture, width, height, 0.02, material);
    picture.world_from_object = AgainstWall(wall, along, 0.01, rng.Uniform(1.3, 1.6), sx, sy);
    picture.support_id = wall_ids[wall];
    picture.support = SynthSupport::kHangingOn;
    placer.ReserveWall(wall, along - width / 2, along + width / 2);
    placer.Add(std::move(picture));
    ++placed;
    p = (p + 1) % 6;
  }

  auto stand_on_floor = [](SynthObject& o) {
    o.support_id = 1;
    o.support = SynthSupport::kStandingOn;
  };
  // Bed with blanket and two identical pillows.
  {
    BedParts bed = Bed(atlas, rng);
    if (auto pose = placer.AgainstAnyWall(rng, bed.bed, 0.05)) {
      bed.bed.world_from_object = *pose;
      stand_on_floor(bed.bed);
      placer.Reserve(Footprint(bed.bed, *pose));
      const int bed_id = placer.Add(std::move(bed.bed));
      const double blanket_y0 = -bed.length / 2 + 0.6, blanket_y1 = bed.length / 2 - 0.03;
      room.blanket_size_m = {bed.width - 0.06, blanket_y1 - blanket_y0};
      SynthObject blanket = MakeObject("blanket", kNyuOtherProp, ObjectSymmetry::kNone,
                                       MakeBlanketSurface(atlas, room.blanket_size_m, rng.Bits()));
      blanket.world_from_object =
          *pose * PlaceOnFloor(0, (blanket_y0 + blanket_y1) / 2, bed.top_z, 0);
      blanket.deformable = true;
      blanket.support_id = bed_id;
      blanket.support = SynthSupport::kLyingOn;
      placer.Add(std::move(blanket));
      const Eigen::AlignedBox2d pillow_area =
          WorldArea(*pose, -bed.width / 2 + 0.27, -bed.length / 2 + 0.25, bed.width / 2 - 0.27,
                    -bed.length / 2 + 0.5);
      for (const double side : {-1.0, 1.0}) {
        SynthObject pillow = Pillow(atlas);
        pillow.world_from_object =
            *pose * PlaceOnFloor(side * bed.width / 4, -bed.length / 2 + 0.3, bed.top_z, 0);
        pillow.movable = true;
        pillow.support_id = bed_id;
        pillow.support = SynthSupport::kLyingOn;
        pillow.support_area = pillow_area;
        pillow.look_alike_group = 1;
        placer.Add(std::move(pillow));
      }
    }
  }
  // Sofa with a pillow.
  {
    double seat_depth = 0;
    SynthObject sofa = Sofa(atlas, rng, &seat_depth);
    const double sofa_length = sofa.local_box.max().x() - sofa.local_box.min().x();
    if (auto pose = placer.AgainstAnyWall(rng, sofa, 0.05)) {
      sofa.world_from_object = *pose;
      stand_on_floor(sofa);
      placer.Reserve(Footprint(sofa, *pose));
      const int sofa_id = placer.Add(std::move(sofa));
      SynthObject pillow = Pillow(atlas);
      pillow.world_from_object =
          *pose * PlaceOnFloor(rng.Uniform(-0.4, 0.4), 0.15, 0.42, rng.Uniform(-0.3, 0.3));
      pillow.movable = true;
      pillow.support_id = sofa_id;
      pillow.support = SynthSupport::kLyingOn;
      pillow.support_area = WorldArea(*pose, -sofa_length / 2 + 0.45, 0.1, sofa_length / 2 - 0.45,
                                      0.1 + seat_depth / 2 - 0.2);
      pillow.look_alike_group = 1;
      placer.Add(std::move(pillow));
    }
  }
  // Cabinets (a lamp on the first), shelves.
  bool lamp_placed = false;
  for (int i = 0; i < 2; ++i) {
    SynthObject cabinet = Cabinet(atlas, rng);
    const double top = cabinet.local_box.max().z();
    const double hx = cabinet.local_box.max().x(), hy = 0.225;
    if (auto pose = placer.AgainstAnyWall(rng, cabinet, 0.05)) {
      cabinet.world_from_object = *pose;
      stand_on_floor(cabinet);
      placer.Reserve(Footprint(cabinet, *pose));
      const int cabinet_id = placer.Add(std::move(cabinet));
      if (!lamp_placed) {
        SynthObject lamp = Lamp(atlas);
        lamp.world_from_object = *pose * PlaceOnFloor(rng.Uniform(-hx + 0.2, hx - 0.2), 0, top, 0);
        lamp.movable = true;
        lamp.support_id = cabinet_id;
        lamp.support = SynthSupport::kStandingOn;
        lamp.support_area = WorldArea(*pose, -hx + 0.15, -hy + 0.15, hx - 0.15, hy - 0.15);
        placer.Add(std::move(lamp));
        lamp_placed = true;
      }
    }
  }
  for (int i = 0; i < 2; ++i) {
    SynthObject shelf = Shelf(atlas, rng);
    if (auto pose = placer.AgainstAnyWall(rng, shelf, 0.05)) {
      shelf.world_from_object = *pose;
      stand_on_floor(shelf);
      placer.Reserve(Footprint(shelf, *pose));
      placer.Add(std::move(shelf));
    }
  }
  // Close-ups of up to two pieces of furniture against the walls (shelves first: books are
  // the most textured), each with a corridor from its front to the walk ellipse.
  {
    int close_ups = 0;
    for (const char* label : {"shelf", "bed", "sofa", "cabinet"}) {
      for (std::size_t i = 0; i < room.objects.size() && close_ups < 2; ++i) {
        const SynthObject& o = room.objects[i];
        if (o.label != label) continue;
        const Eigen::Isometry3d& pose = o.world_from_object;
        const double front = o.local_box.max().y();
        const Eigen::Vector2d base = (pose * Eigen::Vector3d(0, front, 0)).head<2>();
        const Eigen::Vector2d normal = (pose.linear() * Eigen::Vector3d::UnitY()).head<2>();
        double reach = 0;
        while (reach < 2.5 && (base + reach * normal - room.walk_center_m)
                                      .cwiseQuotient(room.walk_radii_m)
                                      .squaredNorm() >= 1.0) {
          reach += 0.02;
        }
        if (reach >= 2.5) continue;
        const bool bed = o.label == std::string("bed");
        const double distance = bed ? rng.Uniform(0.5, 0.7) : rng.Uniform(0.6, 0.8);
        if (distance > reach + 0.05) continue;
        const double half = std::min(0.35, o.local_box.max().x());
        SynthViewSpot spot;
        spot.kind = SynthViewSpot::Kind::kCloseUp;
        spot.corridor = WorldArea(pose, -half, front + 0.02, half, front + reach + 0.05);
        // Corridors may overlap each other (both are free floor), not furniture.
        if (!placer.InsideRoom(spot.corridor) || !placer.FreeOnFloor(spot.corridor, true)) {
          continue;
        }
        const double camera_z = rng.Uniform(1.4, 1.55);
        const Eigen::Vector2d camera = base + distance * normal;
        const Eigen::Vector2d entry = base + std::max(reach + 0.25, distance) * normal;
        spot.camera_m = {camera.x(), camera.y(), camera_z};
        spot.entry_m = {entry.x(), entry.y(), camera_z};
        const double top = o.local_box.max().z();
        // The bed's middle, the books at shelf height, the top front edge of the others.
        spot.target_m = bed ? pose * Eigen::Vector3d(0, 0, 0.5)
                            : pose * Eigen::Vector3d(0, front, std::min(top, 1.15));
        room.view_spots.push_back(spot);
        ++close_ups;
      }
    }
  }
  // Table with identical chairs on its long sides.
  {
    SynthObject table = Table(atlas, rng);
    SynthRng chair_rng = rng.Fork(7);
    const SynthObject chair_template = Chair(atlas, chair_rng);
    const double tl = table.local_box.max().x(), tw = table.local_box.max().y();
    for (int attempt = 0; attempt < 200; ++attempt) {
      const double yaw = kPi / 2 * rng.UniformInt(0, 1);
      const Eigen::Isometry3d pose =
          PlaceOnFloor(rng.Uniform(0.5, sx - 0.5), rng.Uniform(0.5, sy - 0.5), 0, yaw);
      // The group's footprint: table plus chairs on both long sides.
      const Eigen::AlignedBox2d group = WorldArea(pose, -tl - 0.1, -tw - 0.6, tl + 0.1, tw + 0.6);
      if (!placer.InsideRoom(group) || !placer.FreeOnFloor(group)) continue;
      SynthObject probe = table;
      probe.local_box.extend(Eigen::Vector3d(0, -tw - 0.6, 0));
      probe.local_box.extend(Eigen::Vector3d(0, tw + 0.6, 0));
      if (!placer.ClearOfWalk(probe, pose, 0.15)) continue;
      table.world_from_object = pose;
      stand_on_floor(table);
      placer.Reserve(Footprint(table, pose));
      placer.Add(table);
      const int chairs_per_side = tl > 0.7 ? 2 : 1;
      for (const double side : {-1.0, 1.0}) {
        for (int c = 0; c < chairs_per_side; ++c) {
          const double cx = chairs_per_side == 1 ? 0.0 : (c == 0 ? -tl / 2 : tl / 2);
          // Chairs face the table: their front (+y) points to the table centre.
          const Eigen::Isometry3d chair_pose =
              pose * PlaceOnFloor(cx + rng.Uniform(-0.05, 0.05), side * (tw + 0.3), 0,
                                  (side > 0 ? kPi : 0.0) + rng.Uniform(-0.15, 0.15));
          SynthObject chair = chair_template;
          chair.world_from_object = chair_pose;
          chair.movable = true;
          chair.look_alike_group = 2;
          stand_on_floor(chair);
          placer.Reserve(Footprint(chair, chair_pose));
          placer.Add(std::move(chair));
        }
      }
      break;
    }
  }
  // Bins (identical), a rug, and objects that only appear in re-scans.
  {
    const SynthObject bin_template = Bin(atlas);
    for (int i = 0; i < 2; ++i) {
      SynthObject bin = bin_template;
      if (auto pose = placer.AnywhereOnFloor(rng, bin, 0.2, true)) {
        bin.world_from_object = *pose;
        bin.movable = true;
        bin.look_alike_group = 3;
        stand_on_floor(bin);
        placer.Reserve(Footprint(bin, *pose));
        placer.Add(std::move(bin));
      }
    }
    SynthObject rug = Rug(atlas, rng);
    rug.world_from_object = PlaceOnFloor(room.walk_center_m.x() + rng.Uniform(-0.3, 0.3),
                                         room.walk_center_m.y() + rng.Uniform(-0.3, 0.3), 0,
                                         kPi / 2 * rng.UniformInt(0, 1));
    rug.support_id = 1;
    rug.support = SynthSupport::kLyingOn;
    if (placer.FreeOnFloor(Footprint(rug, rug.world_from_object), /*flat=*/true)) {
      placer.Add(std::move(rug));
    }
    for (const double edge : {0.35, 0.45}) {
      SynthObject box = Box(atlas, edge);
      if (auto pose = placer.AnywhereOnFloor(rng, box, 0.2, true)) {
        box.world_from_object = *pose;
        box.movable = true;
        box.in_reference = false;
        stand_on_floor(box);
        placer.Reserve(Footprint(box, *pose));
        placer.Add(std::move(box));
      }
    }
  }
  return room;
}

}  // namespace rio10
