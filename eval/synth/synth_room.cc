#include "eval/synth/synth_room.h"

#include <array>
#include <numbers>
#include <utility>

#include "eval/synth/synth_furniture.h"
#include "eval/synth/synth_placer.h"
#include "eval/synth/synth_random.h"
#include "eval/synth/synth_view_spots.h"

namespace rio10 {

namespace {

constexpr double kPi = std::numbers::pi;

using WallIds = std::array<int, 4>;  // instance ids of walls 0..3

void StandOnFloor(SynthObject& o) {
  o.support_id = 1;
  o.support = SynthSupport::kStandingOn;
}

// Places `o` standing on the floor at `pose`, takes its footprint and returns its instance id.
int AddStanding(SynthPlacer& placer, SynthObject o, const Eigen::Isometry3d& pose) {
  o.world_from_object = pose;
  StandOnFloor(o);
  placer.Reserve(Footprint(o, pose));
  return placer.Add(std::move(o));
}

void AddFloorAndCeiling(SynthRoom& room, SynthPlacer& placer, SynthRng& rng) {
  const double sx = room.size_x_m, sy = room.size_y_m;
  SynthObject floor = MakeFloorSlab(room.atlas, rng, sx, sy);
  floor.world_from_object = PlaceOnFloor(sx / 2, sy / 2, 0, 0);
  floor.structure = true;
  placer.Add(std::move(floor));
  SynthObject ceiling = MakeCeilingSlab(room.atlas, sx, sy);
  ceiling.world_from_object = PlaceOnFloor(sx / 2, sy / 2, room.height_m, 0);
  ceiling.structure = true;
  placer.Add(std::move(ceiling));
}

WallIds AddWalls(SynthRoom& room, SynthPlacer& placer, int accent_wall) {
  WallIds wall_ids{};
  for (int wall = 0; wall < 4; ++wall) {
    const double length = WallLengthM(room, wall);
    SynthObject o = MakeWallSlab(room.atlas, length + 0.2, room.height_m, wall == accent_wall);
    o.world_from_object = PlaceAgainstWall(room, wall, length / 2, 0.0, 0.0);
    o.structure = true;
    StandOnFloor(o);
    wall_ids[wall] = placer.Add(std::move(o));
  }
  return wall_ids;
}

// The door, with a clear area in front of it.
void AddDoor(SynthRoom& room, SynthPlacer& placer, SynthRng& rng, const WallIds& wall_ids) {
  SynthObject door =
      MakeWallItem(room.atlas, "door", kNyuDoor, 0.9, 2.05, 0.05, SynthMaterial::kDoor);
  const int wall = rng.UniformInt(0, 3);
  const double along = rng.Uniform(0.8, WallLengthM(room, wall) - 0.8);
  door.world_from_object = PlaceAgainstWall(room, wall, along, 0.0, 0.0);
  door.structure = true;
  door.support_id = wall_ids[wall];
  door.support = SynthSupport::kAttachedTo;
  placer.ReserveWall(wall, along - 0.6, along + 0.6);
  placer.Reserve(WorldArea(PlaceAgainstWall(room, wall, along, 0.0, 0.0), -0.6, 0.0, 0.6, 1.0));
  placer.Add(std::move(door));
}

void AddWindows(SynthRoom& room, SynthPlacer& placer, SynthRng& rng, const WallIds& wall_ids) {
  const int windows = rng.UniformInt(1, 2);
  for (int i = 0, tries = 0; i < windows && tries < 50; ++tries) {
    const double width = rng.Uniform(1.0, 1.4), height = rng.Uniform(1.0, 1.2);
    const int wall = rng.UniformInt(0, 3);
    const double length = WallLengthM(room, wall);
    const double along = rng.Uniform(width / 2 + 0.3, length - width / 2 - 0.3);
    if (!placer.FreeOnWall(wall, along - width / 2 - 0.1, along + width / 2 + 0.1)) continue;
    SynthObject window = MakeWallItem(room.atlas, "window", kNyuWindow, width, height, 0.04,
                                      SynthMaterial::kWindowSky);
    window.world_from_object = PlaceAgainstWall(room, wall, along, 0.0, 0.95);
    window.structure = true;
    window.support_id = wall_ids[wall];
    window.support = SynthSupport::kAttachedTo;
    placer.ReserveWall(wall, along - width / 2, along + width / 2);
    placer.Add(std::move(window));
    ++i;
  }
}

// Pictures hanging on the walls (one per picture material, some left out).
void AddPictures(SynthRoom& room, SynthPlacer& placer, SynthRng& rng, const WallIds& wall_ids) {
  for (int p = 0, placed = 0, tries = 0; placed < 4 && tries < 80; ++tries) {
    const double width = rng.Uniform(0.5, 0.9), height = rng.Uniform(0.4, 0.7);
    const int wall = rng.UniformInt(0, 3);
    const double length = WallLengthM(room, wall);
    const double along = rng.Uniform(width / 2 + 0.2, length - width / 2 - 0.2);
    if (!placer.FreeOnWall(wall, along - width / 2 - 0.15, along + width / 2 + 0.15)) continue;
    const auto material =
        static_cast<SynthMaterial>(static_cast<int>(SynthMaterial::kPicture0) + p);
    SynthObject picture =
        MakeWallItem(room.atlas, "picture", kNyuPicture, width, height, 0.02, material);
    picture.world_from_object = PlaceAgainstWall(room, wall, along, 0.01, rng.Uniform(1.3, 1.6));
    picture.support_id = wall_ids[wall];
    picture.support = SynthSupport::kHangingOn;
    placer.ReserveWall(wall, along - width / 2, along + width / 2);
    placer.Add(std::move(picture));
    ++placed;
    p = (p + 1) % 6;
  }
}

// A movable pillow lying on a support, kept inside `area` (world x, y) in re-scans.
SynthObject PillowOn(const SynthAtlas& atlas, int support_id, const Eigen::Isometry3d& pose,
                     const Eigen::AlignedBox2d& area) {
  SynthObject pillow = MakePillow(atlas);
  pillow.world_from_object = pose;
  pillow.movable = true;
  pillow.support_id = support_id;
  pillow.support = SynthSupport::kLyingOn;
  pillow.support_area = area;
  pillow.look_alike_group = 1;
  return pillow;
}

// The bed with a blanket and two identical pillows.
void AddBed(SynthRoom& room, SynthPlacer& placer, SynthRng& rng) {
  const SynthAtlas& atlas = room.atlas;
  SynthBed bed = MakeBed(atlas, rng);
  const auto pose = placer.AgainstAnyWall(rng, bed.bed, 0.05);
  if (!pose) return;
  const int bed_id = AddStanding(placer, std::move(bed.bed), *pose);
  const double blanket_y0 = -bed.length_m / 2 + 0.6, blanket_y1 = bed.length_m / 2 - 0.03;
  room.blanket_size_m = {bed.width_m - 0.06, blanket_y1 - blanket_y0};
  SynthObject blanket = MakeSynthObject("blanket", kNyuOtherProp, ObjectSymmetry::kNone,
                                        MakeBlanketSurface(atlas, room.blanket_size_m, rng.Bits()));
  blanket.world_from_object =
      *pose * PlaceOnFloor(0, (blanket_y0 + blanket_y1) / 2, bed.top_z_m, 0);
  blanket.deformable = true;
  blanket.support_id = bed_id;
  blanket.support = SynthSupport::kLyingOn;
  placer.Add(std::move(blanket));
  const Eigen::AlignedBox2d pillow_area =
      WorldArea(*pose, -bed.width_m / 2 + 0.27, -bed.length_m / 2 + 0.25, bed.width_m / 2 - 0.27,
                -bed.length_m / 2 + 0.5);
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Isometry3d pillow_pose =
        *pose * PlaceOnFloor(side * bed.width_m / 4, -bed.length_m / 2 + 0.3, bed.top_z_m, 0);
    placer.Add(PillowOn(atlas, bed_id, pillow_pose, pillow_area));
  }
}

// The sofa with a pillow.
void AddSofa(SynthRoom& room, SynthPlacer& placer, SynthRng& rng) {
  SynthSofa sofa = MakeSofa(room.atlas, rng);
  const double sofa_length = sofa.sofa.local_box.max().x() - sofa.sofa.local_box.min().x();
  const auto pose = placer.AgainstAnyWall(rng, sofa.sofa, 0.05);
  if (!pose) return;
  const int sofa_id = AddStanding(placer, std::move(sofa.sofa), *pose);
  const Eigen::Isometry3d pillow_pose =
      *pose * PlaceOnFloor(rng.Uniform(-0.4, 0.4), 0.15, 0.42, rng.Uniform(-0.3, 0.3));
  placer.Add(PillowOn(room.atlas, sofa_id, pillow_pose,
                      WorldArea(*pose, -sofa_length / 2 + 0.45, 0.1, sofa_length / 2 - 0.45,
                                0.1 + sofa.seat_depth_m / 2 - 0.2)));
}

// Two cabinets, a lamp on the first placed.
void AddCabinetsWithLamp(SynthRoom& room, SynthPlacer& placer, SynthRng& rng) {
  bool lamp_placed = false;
  for (int i = 0; i < 2; ++i) {
    SynthObject cabinet = MakeCabinet(room.atlas, rng);
    const double top = cabinet.local_box.max().z();
    const double hx = cabinet.local_box.max().x(), hy = 0.225;
    const auto pose = placer.AgainstAnyWall(rng, cabinet, 0.05);
    if (!pose) continue;
    const int cabinet_id = AddStanding(placer, std::move(cabinet), *pose);
    if (lamp_placed) continue;
    SynthObject lamp = MakeLamp(room.atlas);
    lamp.world_from_object = *pose * PlaceOnFloor(rng.Uniform(-hx + 0.2, hx - 0.2), 0, top, 0);
    lamp.movable = true;
    lamp.support_id = cabinet_id;
    lamp.support = SynthSupport::kStandingOn;
    lamp.support_area = WorldArea(*pose, -hx + 0.15, -hy + 0.15, hx - 0.15, hy - 0.15);
    placer.Add(std::move(lamp));
    lamp_placed = true;
  }
}

void AddShelves(SynthRoom& room, SynthPlacer& placer, SynthRng& rng) {
  for (int i = 0; i < 2; ++i) {
    SynthObject shelf = MakeShelf(room.atlas, rng);
    if (auto pose = placer.AgainstAnyWall(rng, shelf, 0.05)) {
      AddStanding(placer, std::move(shelf), *pose);
    }
  }
}

// Identical chairs on both long sides of a table at `table_pose`, facing it.
void AddChairsAround(SynthPlacer& placer, SynthRng& rng, const SynthObject& chair_template,
                     const Eigen::Isometry3d& table_pose, double half_length_m,
                     double half_width_m) {
  const double tl = half_length_m, tw = half_width_m;
  const int chairs_per_side = tl > 0.7 ? 2 : 1;
  for (const double side : {-1.0, 1.0}) {
    for (int c = 0; c < chairs_per_side; ++c) {
      const double cx = chairs_per_side == 1 ? 0.0 : (c == 0 ? -tl / 2 : tl / 2);
      // Chairs face the table: their front (+y) points to the table centre.
      const Eigen::Isometry3d chair_pose =
          table_pose * PlaceOnFloor(cx + rng.Uniform(-0.05, 0.05), side * (tw + 0.3), 0,
                                    (side > 0 ? kPi : 0.0) + rng.Uniform(-0.15, 0.15));
      SynthObject chair = chair_template;
      chair.movable = true;
      chair.look_alike_group = 2;
      AddStanding(placer, std::move(chair), chair_pose);
    }
  }
}

// A table with identical chairs on its long sides, where the whole group fits.
void AddTableWithChairs(SynthRoom& room, SynthPlacer& placer, SynthRng& rng) {
  const double sx = room.size_x_m, sy = room.size_y_m;
  SynthObject table = MakeTable(room.atlas, rng);
  SynthRng chair_rng = rng.Fork(7);
  const SynthObject chair_template = MakeChair(room.atlas, chair_rng);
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
    AddStanding(placer, std::move(table), pose);
    AddChairsAround(placer, rng, chair_template, pose, tl, tw);
    return;
  }
}

// Identical bins, a rug under the walk and boxes that only appear in re-scans.
void AddFloorProps(SynthRoom& room, SynthPlacer& placer, SynthRng& rng) {
  const SynthObject bin_template = MakeBin(room.atlas);
  for (int i = 0; i < 2; ++i) {
    SynthObject bin = bin_template;
    if (auto pose = placer.AnywhereOnFloor(rng, bin, 0.2, true)) {
      bin.movable = true;
      bin.look_alike_group = 3;
      AddStanding(placer, std::move(bin), *pose);
    }
  }
  SynthObject rug = MakeRug(room.atlas, rng);
  rug.world_from_object = PlaceOnFloor(room.walk_center_m.x() + rng.Uniform(-0.3, 0.3),
                                       room.walk_center_m.y() + rng.Uniform(-0.3, 0.3), 0,
                                       kPi / 2 * rng.UniformInt(0, 1));
  rug.support_id = 1;
  rug.support = SynthSupport::kLyingOn;
  if (placer.FreeOnFloor(Footprint(rug, rug.world_from_object), /*flat=*/true)) {
    placer.Add(std::move(rug));
  }
  for (const double edge : {0.35, 0.45}) {
    SynthObject box = MakeBox(room.atlas, edge);
    if (auto pose = placer.AnywhereOnFloor(rng, box, 0.2, true)) {
      box.movable = true;
      box.in_reference = false;
      AddStanding(placer, std::move(box), *pose);
    }
  }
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
  const double sx = room.size_x_m, sy = room.size_y_m;
  switch (wall) {
    case 0:
      return PlaceOnFloor(along_m, off_m, z_m, 0.0);
    case 1:
      return PlaceOnFloor(sx - off_m, along_m, z_m, kPi / 2);
    case 2:
      return PlaceOnFloor(sx - along_m, sy - off_m, z_m, kPi);
    default:
      return PlaceOnFloor(off_m, sy - along_m, z_m, -kPi / 2);
  }
}

double WallLengthM(const SynthRoom& room, int wall) {
  return wall % 2 == 0 ? room.size_x_m : room.size_y_m;
}

std::optional<Eigen::Isometry3d> RandomPoseAgainstWall(
    const SynthRoom& room, SynthRng& rng, double half_width_m, double off_m,
    const std::function<bool(const Eigen::Isometry3d&)>& fits) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    const int wall = rng.UniformInt(0, 3);
    const double length = WallLengthM(room, wall);
    if (length < 2 * half_width_m + 0.2) continue;
    const double along = rng.Uniform(half_width_m + 0.1, length - half_width_m - 0.1);
    const Eigen::Isometry3d pose = PlaceAgainstWall(room, wall, along, off_m, 0.0);
    if (fits(pose)) return pose;
  }
  return std::nullopt;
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
  SynthPlacer placer(room);
  // The order of the steps is the order of the random draws: changing it changes every room.
  AddFloorAndCeiling(room, placer, rng);
  const int accent_wall = rng.UniformInt(0, 3);
  const WallIds wall_ids = AddWalls(room, placer, accent_wall);
  AddDoor(room, placer, rng, wall_ids);
  AddWallViewSpots(room, placer, rng, accent_wall);
  AddWindows(room, placer, rng, wall_ids);
  AddPictures(room, placer, rng, wall_ids);
  AddBed(room, placer, rng);
  AddSofa(room, placer, rng);
  AddCabinetsWithLamp(room, placer, rng);
  AddShelves(room, placer, rng);
  AddCloseUpViewSpots(room, placer, rng);
  AddTableWithChairs(room, placer, rng);
  AddFloorProps(room, placer, rng);
  return room;
}

}  // namespace rio10
