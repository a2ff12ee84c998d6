// Hand-held camera paths through a synthetic room (docs/SYNTHETIC.md): the camera walks one
// loop around the room's walk ellipse (radius, height in [1.2, 1.7] m and speed varying
// smoothly), looking across the room at the furniture and walls while turning left and right, with a
// downward pitch and a little roll. Some frames carry motion blur (applied to the colour image
// only; depth and poses are exact). Camera convention of metrics/camera.h.
#pragma once

#include <cstdint>
#include <vector>

#include "eval/synth_room.h"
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
