#include "eval/synth/synth_trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "eval/synth/synth_random.h"

namespace rio10 {
namespace {

constexpr double kPi = std::numbers::pi;

// A smooth signal on u in [0, 1): a few random sinusoids of `min_cycles` to `max_cycles` cycles
// per sequence, amplitude about 1.
struct Wiggle {
  double a[3], f[3], p[3];
  Wiggle(SynthRng& rng, int min_cycles, int max_cycles) {
    for (int i = 0; i < 3; ++i) {
      f[i] = rng.UniformInt(min_cycles, max_cycles);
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

// Where the camera stops and what it looks at; the path walks from one to the next.
struct Keyframe {
  Eigen::Vector3d position_m;
  double yaw_rad = 0, pitch_rad = 0;
  double dwell = 1;     // relative time spent here, panning slowly
  bool perturb = true;  // false: the per-scan jitter would leave a corridor
};

double WrapAngle(double a) { return std::remainder(a, 2 * kPi); }

// Progress along a walk for time x in [0, 1]: speeds up over the first fifth, walks at a
// constant speed, slows down over the last fifth (peak speed 1.25 times the mean).
double Ease(double x) {
  constexpr double kRamp = 0.2, kSpeed = 1.0 / (1.0 - kRamp);
  if (x < kRamp) return kSpeed * x * x / (2 * kRamp);
  if (x > 1 - kRamp) return 1 - kSpeed * (1 - x) * (1 - x) / (2 * kRamp);
  return kSpeed * (x - kRamp / 2);
}

Keyframe LookAt(const Eigen::Vector3d& camera_m, const Eigen::Vector3d& target_m, double dwell) {
  const Eigen::Vector3d d = target_m - camera_m;
  Keyframe k;
  k.position_m = camera_m;
  k.yaw_rad = std::atan2(d.y(), d.x());
  k.pitch_rad = std::atan2(d.z(), d.head<2>().norm());
  k.dwell = dwell;
  return k;
}

// A point of the walk ellipse at `angle` and relative radius r (1 = on the ellipse).
Eigen::Vector3d OnWalk(const SynthRoom& room, double angle, double r, double z_m) {
  return {room.walk_center_m.x() + r * room.walk_radii_m.x() * std::cos(angle),
          room.walk_center_m.y() + r * room.walk_radii_m.y() * std::sin(angle), z_m};
}
double WalkAngle(const SynthRoom& room, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = (p - room.walk_center_m).cwiseQuotient(room.walk_radii_m);
  return std::atan2(d.y(), d.x());
}

// The route of a scene, the same for every scan: one loop around the walk ellipse with a stop
// at each piece of static furniture (looked at from the ellipse, 0.5-2 m away: medium and low
// context) and detours to the view spots. Scans other than the reference add a look along the
// plain wall (a view the training scan never has). Ordered by the angle around the ellipse.
std::vector<Keyframe> SceneRoute(const SynthRoom& room, bool novel_view, SynthRng& rng) {
  struct Stop {
    double angle;
    std::vector<Keyframe> keyframes;
  };
  std::vector<Stop> stops;
  const double walk_r = 0.85;
  for (const SynthObject& o : room.objects) {
    if (o.structure || o.movable || o.support_id != 1 || o.label == "rug") continue;
    const Eigen::AlignedBox2d box = Footprint(o, o.world_from_object);
    const Eigen::Vector2d centre =
        box.center() + Eigen::Vector2d(rng.Uniform(-0.2, 0.2) * box.sizes().x(),
                                       rng.Uniform(-0.2, 0.2) * box.sizes().y());
    const double top = o.local_box.max().z();
    const Eigen::Vector3d target(centre.x(), centre.y(), std::clamp(0.6 * top, 0.4, 1.1));
    const double angle = WalkAngle(room, centre);
    const Eigen::Vector3d camera = OnWalk(room, angle, walk_r, rng.Uniform(1.35, 1.55));
    stops.push_back({angle, {LookAt(camera, target, rng.Uniform(1.0, 2.0))}});
  }
  for (const SynthViewSpot& spot : room.view_spots) {
    Stop stop{WalkAngle(room, spot.entry_m.head<2>()), {}};
    Keyframe entry = LookAt(spot.entry_m, spot.target_m, 0.3);
    Keyframe at = LookAt(spot.camera_m, spot.target_m, 2.0);
    entry.perturb = at.perturb = false;
    stop.keyframes = {entry, at};
    Keyframe back = entry;
    back.dwell = 0.2;
    stop.keyframes.push_back(back);
    stops.push_back(std::move(stop));
  }
  {
    // A look down at the floor in the middle of the room: every scan draws it (so that the
    // route stays the same), only re-scans walk it. Training views look outwards, so these
    // views are far from all of them (novel poses).
    Keyframe down;
    down.position_m = {room.walk_center_m.x(), room.walk_center_m.y(), rng.Uniform(1.4, 1.55)};
    down.yaw_rad = rng.Uniform(-kPi, kPi);
    down.pitch_rad = rng.Uniform(-1.2, -1.05);
    down.dwell = 2.0;
    const double angle = down.yaw_rad + kPi;  // walked to from the side it looks away from
    if (novel_view) stops.push_back({angle, {down}});
  }
  const double start = rng.Uniform(-kPi, kPi);
  const double direction = rng.Bernoulli(0.5) ? 1.0 : -1.0;
  auto order = [&](double angle) {
    const double a = std::fmod(direction * (angle - start) + 4 * kPi, 2 * kPi);
    return a;
  };
  std::stable_sort(stops.begin(), stops.end(),
                   [&](const Stop& a, const Stop& b) { return order(a.angle) < order(b.angle); });
  // Walk stops where the loop has a gap: looking out at the walls from the ellipse.
  std::vector<Keyframe> route;
  for (std::size_t i = 0; i < stops.size(); ++i) {
    const double a0 = order(stops[i].angle);
    const double a1 = i + 1 < stops.size() ? order(stops[i + 1].angle) : 2 * kPi;
    for (const Keyframe& k : stops[i].keyframes) route.push_back(k);
    const int extra = static_cast<int>((a1 - a0) / 1.4);
    for (int e = 1; e <= extra; ++e) {
      const double angle = start + direction * (a0 + (a1 - a0) * e / (extra + 1));
      Keyframe k;
      k.position_m = OnWalk(room, angle, walk_r, rng.Uniform(1.35, 1.55));
      k.yaw_rad = angle + rng.Uniform(-0.4, 0.4);
      k.pitch_rad = rng.Uniform(-0.45, -0.25);
      k.dwell = rng.Uniform(0.5, 1.0);
      route.push_back(k);
    }
  }
  return route;
}

// The scan's jitter of the route's keyframes, then yaw unwrapped so that the camera turns the
// short way.
void PerturbRoute(std::vector<Keyframe>& route, SynthRng& rng) {
  for (Keyframe& k : route) {
    if (k.perturb) {
      k.position_m +=
          Eigen::Vector3d(rng.Normal(0, 0.05), rng.Normal(0, 0.05), rng.Normal(0, 0.03));
    }
    k.yaw_rad += rng.Normal(0, 0.05);
    k.pitch_rad = std::clamp(k.pitch_rad + rng.Normal(0, 0.04), -1.0, 0.3);
    k.dwell *= rng.Uniform(0.6, 1.4);
  }
  for (std::size_t i = 1; i < route.size(); ++i) {
    route[i].yaw_rad = route[i - 1].yaw_rad + WrapAngle(route[i].yaw_rad - route[i - 1].yaw_rad);
  }
}

// Time: a walk from keyframe i - 1 to i takes as long as its distance or turn needs (at
// about 9 cm or 0.12 rad per time unit), then the camera dwells 2.5 units per dwell.
struct RouteTiming {
  std::vector<double> walk, hold;  // per keyframe
  double total = 0;
};

RouteTiming TimeRoute(const std::vector<Keyframe>& route) {
  RouteTiming timing{std::vector<double>(route.size(), 0.0), std::vector<double>(route.size(), 0.0),
                     0.0};
  for (std::size_t i = 0; i < route.size(); ++i) {
    if (i > 0) {
      const double distance = (route[i].position_m - route[i - 1].position_m).norm();
      const double turn = std::hypot(route[i].yaw_rad - route[i - 1].yaw_rad,
                                     route[i].pitch_rad - route[i - 1].pitch_rad);
      timing.walk[i] = std::max({distance / 0.09, turn / 0.12, 1.0});
    }
    timing.hold[i] = 2.5 * route[i].dwell;
    timing.total += timing.walk[i] + timing.hold[i];
  }
  return timing;
}

// The hand's shake over the sequence and the amplitude of the pan while dwelling.
struct HandShake {
  Wiggle x, y, z, yaw, pitch, roll;
  double pan_rad = 0;
};

HandShake DrawHandShake(SynthRng& rng) {
  // Braced initialisers run left to right: the draws keep their order.
  return HandShake{Wiggle(rng, 3, 9), Wiggle(rng, 3, 9), Wiggle(rng, 3, 9),      Wiggle(rng, 3, 9),
                   Wiggle(rng, 3, 9), Wiggle(rng, 2, 6), rng.Uniform(0.08, 0.18)};
}

struct CameraAim {
  Eigen::Vector3d position_m;
  double yaw_rad = 0, pitch_rad = 0;
};

// Where the camera is `local` time units into segment `segment` (walking from the previous
// keyframe, then dwelling with a slow look left and right, back to the keyframe).
CameraAim AimOnRoute(const std::vector<Keyframe>& route, const RouteTiming& timing,
                     std::size_t segment, double local, double pan_rad) {
  const Keyframe& b = route[segment];
  const Keyframe& a = route[segment > 0 ? segment - 1 : 0];
  CameraAim aim{b.position_m, b.yaw_rad, b.pitch_rad};
  const double walk = timing.walk[segment], hold = timing.hold[segment];
  if (local < walk && segment > 0) {
    const double x = local / walk;
    const double s = Ease(x);
    aim.position_m = a.position_m + s * (b.position_m - a.position_m);
    aim.yaw_rad = a.yaw_rad + s * (b.yaw_rad - a.yaw_rad);
    aim.pitch_rad = a.pitch_rad + s * (b.pitch_rad - a.pitch_rad);
  } else if (hold > 0) {
    const double x = std::clamp((local - walk) / hold, 0.0, 1.0);
    aim.yaw_rad += pan_rad * std::sin(2 * kPi * x);
    aim.pitch_rad += 0.3 * pan_rad * std::sin(kPi * x);
  }
  return aim;
}

void DrawMotionBlur(SynthRng& rng, SynthFrame& frame) {
  const double blur = rng.Uniform01();
  if (blur < 0.04) {  // strong motion blur: a fast swing of the hand
    frame.blur_length_px = rng.Uniform(22, 40);
    frame.blur_angle_rad = rng.Uniform(0, kPi);
  } else if (blur < 0.12) {
    frame.blur_length_px = rng.Uniform(5, 15);
    frame.blur_angle_rad = rng.Uniform(0, kPi);
  }
}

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
  std::vector<SynthFrame> frames(static_cast<std::size_t>(std::max(frame_count, 0)));
  if (frame_count <= 0) return frames;
  // The route is the scene's (the same draws for every scan); the jitter, timing, hand shake
  // and blur are the scan's.
  SynthRng route_rng = SynthRng(seed).Fork(static_cast<std::uint64_t>(room.scene) * 1000003 + 5);
  std::vector<Keyframe> route = SceneRoute(room, scan > 1, route_rng);
  SynthRng rng = SynthRng(seed).Fork(static_cast<std::uint64_t>(room.scene) * 1000003 +
                                     static_cast<std::uint64_t>(scan) * 17);
  PerturbRoute(route, rng);
  const RouteTiming timing = TimeRoute(route);
  const HandShake shake = DrawHandShake(rng);
  std::size_t segment = 0;
  double segment_start = 0;
  for (int k = 0; k < frame_count; ++k) {
    const double u = static_cast<double>(k) / frame_count;
    const double t =
        timing.total * (frame_count > 1 ? static_cast<double>(k) / (frame_count - 1) : 0);
    while (segment + 1 < route.size() &&
           t > segment_start + timing.walk[segment] + timing.hold[segment]) {
      segment_start += timing.walk[segment] + timing.hold[segment];
      ++segment;
    }
    const CameraAim aim = AimOnRoute(route, timing, segment, t - segment_start, shake.pan_rad);
    Eigen::Vector3d position = aim.position_m;
    position += Eigen::Vector3d(0.02 * shake.x(u), 0.02 * shake.y(u), 0.015 * shake.z(u));
    position.z() = std::clamp(position.z(), 1.25, 1.65);
    SynthFrame& frame = frames[static_cast<std::size_t>(k)];
    frame.world_from_cam.rotation =
        CameraRotation(aim.yaw_rad + 0.015 * shake.yaw(u), aim.pitch_rad + 0.015 * shake.pitch(u),
                       0.05 * shake.roll(u));
    frame.world_from_cam.translation = position;
    DrawMotionBlur(rng, frame);
  }
  return frames;
}

}  // namespace rio10
