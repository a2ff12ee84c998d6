#include "eval/synth_trajectory.h"

#include <cmath>
#include <numbers>

#include "eval/synth_random.h"

namespace rio10 {
namespace {

constexpr double kPi = std::numbers::pi;

// A smooth periodic signal on u in [0, 1): a few random sinusoids, amplitude about 1.
struct Wiggle {
  double a[3], f[3], p[3];
  explicit Wiggle(SynthRng& rng) {
    for (int i = 0; i < 3; ++i) {
      f[i] = rng.UniformInt(1, 4);
      p[i] = rng.Uniform(0, 2 * kPi);
      a[i] = rng.Uniform(0.2, 0.5);
    }
  }
  double operator()(double u) const {
    double v = 0;
    for (int i = 0; i < 3; ++i) v += a[i] * std::sin(2 * kPi * f[i] * u + p[i]);
    return v;
  }
};

}  // namespace

Eigen::Quaterniond CameraRotation(double yaw_rad, double pitch_rad, double roll_rad) {
  const Eigen::Vector3d forward(std::cos(yaw_rad) * std::cos(pitch_rad),
                                std::sin(yaw_rad) * std::cos(pitch_rad), std::sin(pitch_rad));
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d world_from_cam;
  world_from_cam.col(0) = right;
  world_from_cam.col(1) = down;
  world_from_cam.col(2) = forward;
  const Eigen::Matrix3d roll =
      Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Quaterniond q(world_from_cam * roll);
  q.normalize();
  return q;
}

std::vector<SynthFrame> MakeSynthTrajectory(const SynthRoom& room, int scan, int frame_count,
                                            std::uint64_t seed) {
  SynthRng rng = SynthRng(seed).Fork(static_cast<std::uint64_t>(room.scene) * 1000003 +
                                     static_cast<std::uint64_t>(scan) * 17);
  const double start_angle = rng.Uniform(0, 2 * kPi);
  const double direction = rng.Bernoulli(0.5) ? 1.0 : -1.0;
  const Wiggle radius(rng), height(rng), look(rng), pitch(rng), roll(rng), speed(rng);
  const double base_height = rng.Uniform(1.35, 1.55);
  const double look_amplitude = rng.Uniform(0.8, 1.2);
  std::vector<SynthFrame> frames(static_cast<std::size_t>(std::max(frame_count, 0)));
  for (int k = 0; k < frame_count; ++k) {
    const double u0 = static_cast<double>(k) / frame_count;
    // Speed varies along the loop but the loop still closes (the wiggle is periodic).
    const double u = u0 + 0.03 * speed(u0);
    const double angle = start_angle + direction * 2 * kPi * u;
    const double r = std::clamp(0.8 + 0.25 * radius(u), 0.5, 1.05);
    const Eigen::Vector3d centre(
        room.walk_center_m.x() + r * room.walk_radii_m.x() * std::cos(angle),
        room.walk_center_m.y() + r * room.walk_radii_m.y() * std::sin(angle),
        std::clamp(base_height + 0.2 * height(u), 1.2, 1.7));
    // Looking across the room (inwards, towards the far side) while turning left and right.
    const double yaw = angle + kPi + look_amplitude * look(u);
    const double pitch_rad = -0.3 + 0.2 * pitch(u);
    const double roll_rad = 0.06 * roll(u);
    SynthFrame& frame = frames[static_cast<std::size_t>(k)];
    frame.world_from_cam.rotation = CameraRotation(yaw, pitch_rad, roll_rad);
    frame.world_from_cam.translation = centre;
    if (rng.Bernoulli(0.12)) {
      frame.blur_length_px = rng.Uniform(5, 15);
      frame.blur_angle_rad = rng.Uniform(0, kPi);
    }
  }
  return frames;
}

}  // namespace rio10
