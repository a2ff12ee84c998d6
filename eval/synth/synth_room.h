// The layout of one synthetic room (docs/SYNTHETIC.md): floor, ceiling, four walls, a door and
// windows, and furniture as textured primitive assemblies (tables, chairs, a bed with pillows
// and a blanket, a sofa, cabinets, shelves, a wardrobe, bins, lamps, pictures, a rug). World frame:
// metres, +Z up, the floor is z = 0 over [0, size_x] x [0, size_y]. Every object is built in its
// own frame (origin at the centre of its footprint, base at z = 0) and placed by a rigid
// world_from_object, so a re-scan only changes that transform (eval/synth/synth_rescan.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "eval/synth/synth_geometry.h"
#include "eval/synth/synth_random.h"
#include "eval/synth/synth_texture.h"
#include "metrics/object_symmetry.h"

namespace rio10 {

// How an object rests on its support (3DSSG support predicates, docs/METRICS.md#scene-retrieval).
enum class SynthSupport { kNone, kStandingOn, kLyingOn, kHangingOn, kAttachedTo };

struct SynthObject {
  int instance_id = 0;  // unique within the scene, the same in every scan of it
  std::string label;    // 3RScan-style label ("chair", "wall", ...)
  int global_id = 0;    // NYU40 class id (the global class id of every output)
  ObjectSymmetry symmetry = ObjectSymmetry::kNone;  // about +Z through the object centre
  SynthSurface local;                               // geometry in the object frame
  Eigen::AlignedBox3d local_box;                    // bounding box of `local`
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();  // where it first is
  bool structure = false;    // floor, ceiling, walls, door, windows: never change
  bool movable = false;      // may move rigidly or disappear in re-scans
  bool in_reference = true;  // false: only appears in some re-scans
  bool deformable = false;   // the blanket: its surface is rebuilt per scan
  // The wardrobe: every re-scan removes it or moves it far, to another wall (a large change).
  bool relocatable = false;
  int support_id = 0;  // instance it stands / lies / hangs on (0 = none)
  SynthSupport support = SynthSupport::kNone;
  int look_alike_group = 0;  // > 0: geometrically identical to the others of the group
  // Movable objects on a support stay inside this rectangle of the support's top (world x, y).
  Eigen::AlignedBox2d support_area;
};

// A place the camera path visits in every scan, reached from the walk ellipse through a floor
// corridor that furniture keeps clear of in every scan.
struct SynthViewSpot {
  enum class Kind {
    kPlainWall,  // a plain stretch of wall seen from about 1 m (texture-less, low context)
    kChange,     // the wardrobe's place in the reference scan (a large change in re-scans)
    kCloseUp,    // about 1 m in front of a piece of furniture (low context)
  };
  Kind kind = Kind::kPlainWall;
  int wall = 0;                  // the wall it faces (numbering of PlaceAgainstWall)
  Eigen::Vector3d camera_m;      // where the camera stands
  Eigen::Vector3d target_m;      // the point it looks at
  Eigen::Vector3d entry_m;       // where the corridor meets the walk ellipse
  Eigen::AlignedBox2d corridor;  // floor (world x, y) kept clear, wall to ellipse
};

struct SynthRoom {
  int scene = 1;
  double size_x_m = 0, size_y_m = 0, height_m = 0;
  SynthAtlas atlas;
  std::vector<SynthObject> objects;  // ordered by instance id (1, 2, ...)
  // The camera walks inside this ellipse (centre, semi-axes); furniture keeps clear of it.
  Eigen::Vector2d walk_center_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d walk_radii_m = Eigen::Vector2d::Zero();
  // The blanket's sheet in its object frame (for rebuilding it deformed).
  Eigen::Vector2d blanket_size_m = Eigen::Vector2d::Zero();
  std::vector<SynthViewSpot> view_spots;  // one plain wall, one change, up to two close-ups
};

// Deterministic for (scene, seed). The object builders are in eval/synth/synth_furniture.h.
SynthRoom MakeSynthRoom(int scene, std::uint64_t seed);

// world_from_object for a position on the floor plane (z) and a turn about +Z.
Eigen::Isometry3d PlaceOnFloor(double x_m, double y_m, double z_m, double yaw_rad);

// True when the object's footprint rectangle at `world_from_object` stays outside the camera's
// walk ellipse grown by margin_m.
bool ClearOfWalk(const SynthRoom& room, const SynthObject& object,
                 const Eigen::Isometry3d& world_from_object, double margin_m);
// True when a footprint box overlaps none of the view spots' corridors.
bool ClearOfViewSpots(const SynthRoom& room, const Eigen::AlignedBox2d& footprint);
// world_from_object for an object with its back (local -y) to a wall, facing into the room.
// Walls are numbered 0: y = 0, 1: x = size_x, 2: y = size_y, 3: x = 0; `along_m` runs along
// the wall, `off_m` away from it.
Eigen::Isometry3d PlaceAgainstWall(const SynthRoom& room, int wall, double along_m, double off_m,
                                   double z_m);
double WallLengthM(const SynthRoom& room, int wall);
// Up to 200 random spots along random walls for an object whose back is off_m from the wall
// (its origin at least half_width_m + 0.1 from the wall's ends): the first pose `fits` accepts.
std::optional<Eigen::Isometry3d> RandomPoseAgainstWall(
    const SynthRoom& room, SynthRng& rng, double half_width_m, double off_m,
    const std::function<bool(const Eigen::Isometry3d&)>& fits);
// True when a footprint box stays 3 cm inside the walls.
bool InsideRoom(const SynthRoom& room, const Eigen::AlignedBox2d& footprint);

// The footprint (world x, y box) of an object at a pose: the box of its transformed local box.
Eigen::AlignedBox2d Footprint(const SynthObject& object,
                              const Eigen::Isometry3d& world_from_object);

}  // namespace rio10
