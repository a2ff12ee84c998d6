// Scans of a synthetic room (docs/SYNTHETIC.md): scan 1 is the reference (training) scan;
// every later scan changes the room like a real re-scan does: movable objects move rigidly
// (the transform is recorded), disappear, or appear; the wardrobe is removed or moved far to
// another wall (a large change at its reference place); the blanket deforms; the lighting changes
// as a global colour gain per channel on the rendered colour. All scans share one world frame.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "eval/synth/synth_room.h"
#include "render/mesh.h"

namespace rio10 {

struct SynthObjectState {
  bool present = true;
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  std::uint64_t deformation_seed = 0;  // deformable objects only
};

struct SynthScan {
  int scan = 1;                               // 1 = reference
  std::vector<SynthObjectState> objects;      // parallel to SynthRoom::objects
  std::array<double, 3> color_gain{1, 1, 1};  // lighting: r, g, b multipliers on rendered colour
};

// Deterministic for (room, scan, seed). Scan 1 is the room as generated.
SynthScan MakeSynthScan(const SynthRoom& room, int scan, std::uint64_t seed);

// The scan's surface as one mesh: the atlas as texture, per-corner UVs, per-vertex instance ids
// (SynthObject::instance_id), class ids (NYU40) and colours (the texel under the vertex).
Mesh BuildScanMesh(const SynthRoom& room, const SynthScan& scan);

// The rigid transform that moves an object from the reference scan into `scan`
// (rescan_from_reference = world_from_object(scan) * inverse(world_from_object(reference))).
Eigen::Isometry3d RescanFromReference(const SynthScan& reference, const SynthScan& scan,
                                      std::size_t object_index);

}  // namespace rio10
