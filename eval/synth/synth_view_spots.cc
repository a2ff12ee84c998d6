#include "eval/synth/synth_view_spots.h"

#include <algorithm>
#include <optional>
#include <string>
#include <utility>

#include "eval/synth/synth_furniture.h"

namespace rio10 {
namespace {

struct WallSpot {
  SynthViewSpot spot;
  double along_m = 0;      // where along the wall it is
  double wall_half_m = 0;  // half the stretch of wall it takes
};

// One try of a spot of `kind` on `wall` at a random place along it; nullopt when the stretch
// of wall or the corridor is taken or the walk ellipse is out of reach.
std::optional<WallSpot> TryWallSpot(const SynthRoom& room, const SynthPlacer& placer, SynthRng& rng,
                                    SynthViewSpot::Kind kind, int wall, double wardrobe_half_m,
                                    double wardrobe_depth_m) {
  const bool change = kind == SynthViewSpot::Kind::kChange;
  const double half = change ? wardrobe_half_m + 0.1 : 0.6;
  const double length = WallLengthM(room, wall);
  const double along_radius = wall % 2 == 0 ? room.walk_radii_m.x() : room.walk_radii_m.y();
  const double along = length / 2 + rng.Uniform(-0.6, 0.6) * along_radius;
  const double wall_half = change ? half : 0.8;
  if (!placer.FreeOnWall(wall, along - wall_half - 0.1, along + wall_half + 0.1)) {
    return std::nullopt;
  }
  const Eigen::Isometry3d at_wall = PlaceAgainstWall(room, wall, along, 0.0, 0.0);
  const Eigen::Vector2d base = at_wall.translation().head<2>();
  const Eigen::Vector2d normal = (at_wall.linear() * Eigen::Vector3d::UnitY()).head<2>();
  const double reach = ReachToWalkM(room, base, normal, 4.0);
  if (reach >= 4.0) return std::nullopt;
  WallSpot out;
  out.along_m = along;
  out.wall_half_m = wall_half;
  SynthViewSpot& spot = out.spot;
  spot.kind = kind;
  spot.wall = wall;
  spot.corridor = WorldArea(at_wall, -half, 0.0, half, reach + 0.05);
  if (!placer.FreeOnFloor(spot.corridor, true)) return std::nullopt;
  const double camera_z = rng.Uniform(1.4, 1.55);
  const double camera_off =
      change ? wardrobe_depth_m + 0.05 + rng.Uniform(1.3, 1.5) : rng.Uniform(1.0, 1.2);
  const Eigen::Vector2d camera = base + camera_off * normal;
  spot.camera_m = {camera.x(), camera.y(), camera_z};
  const Eigen::Vector2d entry = base + std::max(reach + 0.25, camera_off) * normal;
  spot.entry_m = {entry.x(), entry.y(), camera_z};
  if (change) {
    spot.target_m = {base.x(), base.y(), 1.05};
    spot.target_m.head<2>() += (0.5 * wardrobe_depth_m) * normal;
  } else {
    spot.target_m = {base.x(), base.y(), camera_z + rng.Uniform(-0.1, 0.05)};
  }
  return out;
}

void PlaceWardrobeAt(SynthPlacer& placer, const SynthRoom& room, SynthObject wardrobe, int wall,
                     double along_m) {
  wardrobe.world_from_object =
      PlaceAgainstWall(room, wall, along_m, -wardrobe.local_box.min().y() + 0.05, 0.0);
  wardrobe.movable = true;
  wardrobe.relocatable = true;
  wardrobe.support_id = 1;
  wardrobe.support = SynthSupport::kStandingOn;
  placer.Reserve(Footprint(wardrobe, wardrobe.world_from_object));
  placer.Add(std::move(wardrobe));
}

// A close-up of furniture `o` from 0.5-0.8 m; nullopt when its corridor is not free or the walk
// ellipse is out of reach.
std::optional<SynthViewSpot> TryCloseUp(const SynthRoom& room, const SynthPlacer& placer,
                                        SynthRng& rng, const SynthObject& o) {
  const Eigen::Isometry3d& pose = o.world_from_object;
  const double front = o.local_box.max().y();
  const Eigen::Vector2d base = (pose * Eigen::Vector3d(0, front, 0)).head<2>();
  const Eigen::Vector2d normal = (pose.linear() * Eigen::Vector3d::UnitY()).head<2>();
  const double reach = ReachToWalkM(room, base, normal, 2.5);
  if (reach >= 2.5) return std::nullopt;
  const bool bed = o.label == std::string("bed");
  const double distance = bed ? rng.Uniform(0.5, 0.7) : rng.Uniform(0.6, 0.8);
  if (distance > reach + 0.05) return std::nullopt;
  const double half = std::min(0.35, o.local_box.max().x());
  SynthViewSpot spot;
  spot.kind = SynthViewSpot::Kind::kCloseUp;
  spot.corridor = WorldArea(pose, -half, front + 0.02, half, front + reach + 0.05);
  // Corridors may overlap each other (both are free floor), not furniture.
  if (!placer.InsideRoom(spot.corridor) || !placer.FreeOnFloor(spot.corridor, true)) {
    return std::nullopt;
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
  return spot;
}

}  // namespace

void AddWallViewSpots(SynthRoom& room, SynthPlacer& placer, SynthRng& rng, int accent_wall) {
  SynthObject wardrobe = MakeWardrobe(room.atlas, rng);
  const double wardrobe_half = wardrobe.local_box.max().x();
  const double wardrobe_depth = wardrobe.local_box.max().y() - wardrobe.local_box.min().y();
  int used_wall = -1;
  for (const SynthViewSpot::Kind kind :
       {SynthViewSpot::Kind::kChange, SynthViewSpot::Kind::kPlainWall}) {
    const bool change = kind == SynthViewSpot::Kind::kChange;
    for (int attempt = 0; attempt < 100; ++attempt) {
      const int wall = rng.UniformInt(0, 3);
      if (wall == used_wall || (!change && wall == accent_wall)) continue;
      const std::optional<WallSpot> found =
          TryWallSpot(room, placer, rng, kind, wall, wardrobe_half, wardrobe_depth);
      if (!found) continue;
      if (change) PlaceWardrobeAt(placer, room, std::move(wardrobe), wall, found->along_m);
      placer.ReserveWall(wall, found->along_m - found->wall_half_m,
                         found->along_m + found->wall_half_m);
      room.view_spots.push_back(found->spot);
      used_wall = wall;
      break;
    }
  }
}

void AddCloseUpViewSpots(SynthRoom& room, const SynthPlacer& placer, SynthRng& rng) {
  int close_ups = 0;
  for (const char* label : {"shelf", "bed", "sofa", "cabinet"}) {
    for (std::size_t i = 0; i < room.objects.size() && close_ups < 2; ++i) {
      if (room.objects[i].label != label) continue;
      if (const auto spot = TryCloseUp(room, placer, rng, room.objects[i])) {
        room.view_spots.push_back(*spot);
        ++close_ups;
      }
    }
  }
}

}  // namespace rio10
