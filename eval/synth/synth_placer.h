// Free-space bookkeeping while a synthetic room is furnished (eval/synth/synth_room.cc): the floor
// boxes and wall stretches taken so far, and random placement against a wall or on the floor.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "eval/synth/synth_random.h"
#include "eval/synth/synth_room.h"

namespace rio10 {

class SynthPlacer {
 public:
  explicit SynthPlacer(SynthRoom& room) : room_(room) {}

  bool InsideRoom(const Eigen::AlignedBox2d& box) const { return rio10::InsideRoom(room_, box); }
  bool ClearOfWalk(const SynthObject& object, const Eigen::Isometry3d& pose,
                   double margin_m) const {
    return rio10::ClearOfWalk(room_, object, pose, margin_m);
  }
  // Free of the furniture placed so far and, unless `flat` (the rug lying on the floor, a
  // corridor), of the view spots' corridors.
  bool FreeOnFloor(const Eigen::AlignedBox2d& box, bool flat = false) const;
  void Reserve(const Eigen::AlignedBox2d& box) { floor_boxes_.push_back(box); }
  bool FreeOnWall(int wall, double lo_m, double hi_m) const;
  void ReserveWall(int wall, double lo_m, double hi_m) {
    wall_intervals_.push_back({wall, lo_m, hi_m});
  }

  // Appends the object with the next instance id and returns that id.
  int Add(SynthObject object);

  // Tries random spots with the object's back to a wall; the pose on success.
  std::optional<Eigen::Isometry3d> AgainstAnyWall(SynthRng& rng, const SynthObject& object,
                                                  double off_from_wall_m) const;
  std::optional<Eigen::Isometry3d> AnywhereOnFloor(SynthRng& rng, const SynthObject& object,
                                                   double walk_margin_m, bool any_yaw) const;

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
                              double y1);

// How far from `base` along `normal` the walk ellipse starts, in 2 cm steps; max_m or more when
// it is not reached within max_m.
double ReachToWalkM(const SynthRoom& room, const Eigen::Vector2d& base,
                    const Eigen::Vector2d& normal, double max_m);

}  // namespace rio10
