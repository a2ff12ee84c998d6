#include "eval/synth/synth_rescan.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "eval/synth/synth_furniture.h"
#include "eval/synth/synth_random.h"

namespace rio10 {
namespace {

constexpr double kPi = std::numbers::pi;

bool Overlaps(const Eigen::AlignedBox2d& box, const std::vector<Eigen::AlignedBox2d>& others) {
  for (const Eigen::AlignedBox2d& other : others) {
    if (other.intersects(box)) return true;
  }
  return false;
}

// The reference scan's state: every object where the room puts it, the reference blanket.
SynthScan ReferenceState(const SynthRoom& room, int scan, std::uint64_t seed) {
  SynthScan out;
  out.scan = scan;
  out.objects.resize(room.objects.size());
  SynthRng blanket_rng = SynthRng(seed).Fork(static_cast<std::uint64_t>(room.scene) * 7919);
  const std::uint64_t reference_blanket_seed = blanket_rng.Bits();
  for (std::size_t i = 0; i < room.objects.size(); ++i) {
    out.objects[i].present = room.objects[i].in_reference;
    out.objects[i].world_from_object = room.objects[i].world_from_object;
    out.objects[i].deformation_seed = reference_blanket_seed;
  }
  return out;
}

// New blanket wrinkles, and which movable objects are present in this re-scan.
void DrawPresence(const SynthRoom& room, SynthRng& rng, SynthScan& out) {
  for (std::size_t i = 0; i < room.objects.size(); ++i) {
    const SynthObject& o = room.objects[i];
    if (o.deformable) out.objects[i].deformation_seed = rng.Bits();
    if (!o.movable) continue;
    out.objects[i].present = o.in_reference ? !rng.Bernoulli(0.15) : rng.Bernoulli(0.6);
    if (o.relocatable) out.objects[i].present = !rng.Bernoulli(0.4);
  }
}

// The footprints of the present objects on a support (floor objects have support 1) in this
// scan, but object `except`.
std::vector<Eigen::AlignedBox2d> FootprintsOn(const SynthRoom& room, const SynthScan& out,
                                              int support_id, std::size_t except) {
  std::vector<Eigen::AlignedBox2d> boxes;
  for (std::size_t j = 0; j < room.objects.size(); ++j) {
    const SynthObject& other = room.objects[j];
    if (j == except || !out.objects[j].present || other.structure) continue;
    if (other.support == SynthSupport::kLyingOn && other.support_id == 1) continue;  // the rug
    if (other.support_id != support_id) continue;
    boxes.push_back(Footprint(other, out.objects[j].world_from_object));
  }
  return boxes;
}

// Wall items (door, windows, pictures) that a relocated wardrobe must not cover.
std::vector<Eigen::AlignedBox2d> WallItemBoxes(const SynthRoom& room) {
  std::vector<Eigen::AlignedBox2d> wall_items;
  for (const SynthObject& o : room.objects) {
    if (o.support == SynthSupport::kAttachedTo || o.support == SynthSupport::kHangingOn) {
      Eigen::AlignedBox2d box = Footprint(o, o.world_from_object);
      box.extend(box.min() - Eigen::Vector2d::Constant(0.15));
      box.extend(box.max() + Eigen::Vector2d::Constant(0.15));
      wall_items.push_back(box);
    }
  }
  return wall_items;
}

// The wardrobe moved far, to another place against a wall; nullopt when there is no room.
std::optional<Eigen::Isometry3d> RelocatedPose(const SynthRoom& room, const SynthScan& out,
                                               SynthRng& rng, std::size_t i,
                                               const std::vector<Eigen::AlignedBox2d>& wall_items) {
  const SynthObject& o = room.objects[i];
  const Eigen::Isometry3d start = o.world_from_object;
  const double back = -o.local_box.min().y() + 0.05;
  const double half_x = o.local_box.max().x();
  return RandomPoseAgainstWall(room, rng, half_x, back, [&](const Eigen::Isometry3d& pose) {
    const Eigen::AlignedBox2d box = Footprint(o, pose);
    return !((pose.translation() - start.translation()).norm() < 1.5) && InsideRoom(room, box) &&
           ClearOfWalk(room, o, pose, 0.35) && ClearOfViewSpots(room, box) &&
           !Overlaps(box, FootprintsOn(room, out, 1, i)) && !Overlaps(box, wall_items);
  });
}

// A movable object shifted on the floor near its place, or anywhere in its support area;
// nullopt when no try fits (it stays).
std::optional<Eigen::Isometry3d> MovedPose(const SynthRoom& room, const SynthScan& out,
                                           SynthRng& rng, std::size_t i) {
  const SynthObject& o = room.objects[i];
  const Eigen::Isometry3d start = o.world_from_object;
  for (int attempt = 0; attempt < 40; ++attempt) {
    Eigen::Isometry3d pose = start;
    if (o.support_id == 1) {
      const double yaw_sigma = o.symmetry == ObjectSymmetry::kRotational ? 0.0 : 0.6;
      const Eigen::Vector3d t =
          start.translation() + Eigen::Vector3d(rng.Normal(0, 0.35), rng.Normal(0, 0.35), 0);
      pose =
          PlaceOnFloor(t.x(), t.y(), t.z(), 0) *
          Eigen::Isometry3d(Eigen::AngleAxisd(rng.Normal(0, yaw_sigma), Eigen::Vector3d::UnitZ())) *
          Eigen::Isometry3d(start.linear());
      const Eigen::AlignedBox2d box = Footprint(o, pose);
      if (!InsideRoom(room, box) || !ClearOfWalk(room, o, pose, 0.1) ||
          !ClearOfViewSpots(room, box) || Overlaps(box, FootprintsOn(room, out, 1, i))) {
        continue;
      }
    } else {
      const double radius = 0.5 * (o.local_box.max() - o.local_box.min()).head<2>().norm();
      const Eigen::AlignedBox2d& area = o.support_area;
      const double x = rng.Uniform(area.min().x(), area.max().x());
      const double y = rng.Uniform(area.min().y(), area.max().y());
      const double yaw = rng.Uniform(-kPi, kPi);
      pose = PlaceOnFloor(x, y, start.translation().z(), yaw);
      const Eigen::AlignedBox2d box = Footprint(o, pose);
      // Stays on its support: the centre in the area, and away from others on it.
      if (Overlaps(box, FootprintsOn(room, out, o.support_id, i)) || radius <= 0) continue;
    }
    return pose;
  }
  return std::nullopt;
}

}  // namespace

SynthScan MakeSynthScan(const SynthRoom& room, int scan, std::uint64_t seed) {
  SynthRng rng = SynthRng(seed).Fork(static_cast<std::uint64_t>(room.scene) * 1000 +
                                     static_cast<std::uint64_t>(scan));
  SynthScan out = ReferenceState(room, scan, seed);
  if (scan == 1) return out;

  const double gain = rng.Uniform(0.7, 1.2);
  for (double& g : out.color_gain) g = gain * (1.0 + rng.Uniform(-0.08, 0.08));
  // Decide presence first, then move movable objects one by one, avoiding the footprints of
  // everything already placed in this scan (static objects first).
  DrawPresence(room, rng, out);
  const std::vector<Eigen::AlignedBox2d> wall_items = WallItemBoxes(room);
  for (std::size_t i = 0; i < room.objects.size(); ++i) {
    const SynthObject& o = room.objects[i];
    if (o.relocatable) {
      if (!out.objects[i].present) continue;
      const auto pose = RelocatedPose(room, out, rng, i, wall_items);
      if (pose) out.objects[i].world_from_object = *pose;
      out.objects[i].present = pose.has_value();
      continue;
    }
    if (!o.movable || !out.objects[i].present || !rng.Bernoulli(0.6)) continue;
    if (const auto pose = MovedPose(room, out, rng, i)) out.objects[i].world_from_object = *pose;
  }
  return out;
}

Mesh BuildScanMesh(const SynthRoom& room, const SynthScan& scan) {
  Mesh mesh;
  mesh.texture = room.atlas.image;
  for (std::size_t i = 0; i < room.objects.size(); ++i) {
    const SynthObject& o = room.objects[i];
    const SynthObjectState& state = scan.objects[i];
    if (!state.present) continue;
    const SynthSurface local =
        o.deformable ? MakeBlanketSurface(room.atlas, room.blanket_size_m, state.deformation_seed)
                     : o.local;
    const int base = static_cast<int>(mesh.vertices.size());
    for (const Eigen::Vector3d& v : local.vertices) {
      mesh.vertices.push_back((state.world_from_object * v).cast<float>());
      mesh.vertex_instance_ids.push_back(static_cast<std::uint16_t>(o.instance_id));
      mesh.vertex_class_ids.push_back(static_cast<std::uint16_t>(o.global_id));
    }
    mesh.vertex_colors.resize(mesh.vertices.size());
    for (std::size_t t = 0; t < local.triangles.size(); ++t) {
      const Eigen::Vector3i tri = local.triangles[t] + Eigen::Vector3i::Constant(base);
      mesh.triangles.push_back(tri);
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector2f uv = local.corner_uvs[t * 3 + static_cast<std::size_t>(c)];
        mesh.corner_uvs.push_back(uv);
        const int col =
            std::clamp(static_cast<int>(uv.x() * mesh.texture.width), 0, mesh.texture.width - 1);
        const int row = std::clamp(static_cast<int>((1.0f - uv.y()) * mesh.texture.height), 0,
                                   mesh.texture.height - 1);
        mesh.vertex_colors[static_cast<std::size_t>(tri[c])] = mesh.texture.at(col, row);
      }
    }
  }
  return mesh;
}

Eigen::Isometry3d RescanFromReference(const SynthScan& reference, const SynthScan& scan,
                                      std::size_t object_index) {
  return scan.objects[object_index].world_from_object *
         reference.objects[object_index].world_from_object.inverse();
}

}  // namespace rio10
