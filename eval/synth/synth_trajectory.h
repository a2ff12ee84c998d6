// Hand-held camera paths through a synthetic room (docs/SYNTHETIC.md): every scan of a scene
// walks the same route with its own jitter and timing: a loop around the walk ellipse that
// stops at each piece of static furniture (looking at it from 0.5-2 m), detours through
// corridors to the view spots (close-ups of furniture, a plain wall, the wardrobe's place) and,
// in re-scans only, a look down at the floor in the middle of the room that the training scan
// never has. Some frames carry motion blur, a few strong (applied to the colour image only;
// depth and poses are exact). Camera convention of metrics/camera.h.
#pragma once

#include <cstdint>
#include <vector>

#include "eval/synth/synth_room.h"
#include "metrics/camera.h"

namespace rio10 {

struct SynthFrame {
  Pose world_from_cam;
  double blur_length_px = 0;  // 0 = sharp; a line kernel of this length (at 540 px width)
  double blur_angle_rad = 0;  // direction of the blur line in the image (0 = horizontal)
};

// Deterministic for (room, scan, frame_count, seed); different scans take different paths.
std::vector<SynthFrame> MakeSynthTrajectory(const SynthRoom& room, int scan, int frame_count,
                                            std::uint64_t seed);

// Camera-to-world rotation of a camera at yaw (about +Z, 0 = looking along +X), pitch (up
// positive) and roll (about the viewing direction), all in radians.
Eigen::Quaterniond CameraRotation(double yaw_rad, double pitch_rad, double roll_rad);

}  // namespace rio10
