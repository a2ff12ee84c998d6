#include "eval/synth/synth_placer.h"

#include <algorithm>
#include <numbers>
#include <utility>

namespace rio10 {

bool SynthPlacer::FreeOnFloor(const Eigen::AlignedBox2d& box, bool flat) const {
  for (const Eigen::AlignedBox2d& other : floor_boxes_) {
    if (other.intersects(box)) return false;
  }
  return flat || rio10::ClearOfViewSpots(room_, box);
}

bool SynthPlacer::FreeOnWall(int wall, double lo_m, double hi_m) const {
  for (const auto& [w, a, b] : wall_intervals_) {
    if (w == wall && lo_m < b && a < hi_m) return false;
  }
  return true;
}

int SynthPlacer::Add(SynthObject object) {
  object.instance_id = static_cast<int>(room_.objects.size()) + 1;
  room_.objects.push_back(std::move(object));
  return room_.objects.back().instance_id;
}

std::optional<Eigen::Isometry3d> SynthPlacer::AgainstAnyWall(SynthRng& rng,
                                                             const SynthObject& object,
                                                             double off_from_wall_m) const {
  const double half_x = std::max(-object.local_box.min().x(), object.local_box.max().x());
  const double back = -object.local_box.min().y();
  return RandomPoseAgainstWall(
      room_, rng, half_x, back + off_from_wall_m, [&](const Eigen::Isometry3d& pose) {
        const Eigen::AlignedBox2d box = Footprint(object, pose);
        return InsideRoom(box) && FreeOnFloor(box) && ClearOfWalk(object, pose, 0.35);
      });
}

std::optional<Eigen::Isometry3d> SynthPlacer::AnywhereOnFloor(SynthRng& rng,
                                                              const SynthObject& object,
                                                              double walk_margin_m,
                                                              bool any_yaw) const {
  constexpr double kPi = std::numbers::pi;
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

Eigen::AlignedBox2d WorldArea(const Eigen::Isometry3d& pose, double x0, double y0, double x1,
                              double y1) {
  Eigen::AlignedBox2d box;
  for (const double x : {x0, x1}) {
    for (const double y : {y0, y1}) box.extend((pose * Eigen::Vector3d(x, y, 0)).head<2>());
  }
  return box;
}

double ReachToWalkM(const SynthRoom& room, const Eigen::Vector2d& base,
                    const Eigen::Vector2d& normal, double max_m) {
  auto inside_walk = [&](const Eigen::Vector2d& p) {
    return (p - room.walk_center_m).cwiseQuotient(room.walk_radii_m).squaredNorm() < 1.0;
  };
  double reach = 0;
  while (reach < max_m && !inside_walk(base + reach * normal)) reach += 0.02;
  return reach;
}

}  // namespace rio10
