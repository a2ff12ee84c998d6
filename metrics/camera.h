// Pinhole camera and pose conventions (docs/METRICS.md), shared by the renderer and DCRE.
//
// Camera frame: x right, y down, z forward (the camera looks along +z). Pixel (col, row) is
// addressed by its integer indices with no +0.5 offset, as in the official RIO10 evaluator:
// a camera-frame point X projects to (fx * X.x / X.z + cx, fy * X.y / X.z + cy).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rio10 {

// The official RIO10 images are 540 wide x 960 high (portrait).
inline constexpr int kRio10ImageWidthPx = 540;
inline constexpr int kRio10ImageHeightPx = 960;

// Focal lengths and principal point in pixels, for an image of width_px x height_px.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width_px = kRio10ImageWidthPx;
  int height_px = kRio10ImageHeightPx;

  // The same camera for an image of another size: fx, fy, cx, cy all scale by
  // new_width_px / width_px (the official evaluator does exactly this for depth maps smaller
  // than the colour images; docs/FORMATS.md#dataset-layout).
  Intrinsics ScaledTo(int new_width_px, int new_height_px) const {
    const double s = static_cast<double>(new_width_px) / width_px;
    return {fx * s, fy * s, cx * s, cy * s, new_width_px, new_height_px};
  }
  // The point at depth z_m (metres, camera z) seen at pixel (col, row).
  Eigen::Vector3d BackProject(double col, double row, double z_m) const {
    return {z_m * (col - cx) / fx, z_m * (row - cy) / fy, z_m};
  }
  // Pixel coordinates of a camera-frame point (no check of z > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_cam) const {
    return {fx * point_in_cam.x() / point_in_cam.z() + cx,
            fy * point_in_cam.y() / point_in_cam.z() + cy};
  }
  friend bool operator==(const Intrinsics&, const Intrinsics&) = default;
};

// A rigid camera pose that maps camera coordinates to world coordinates (metres):
// point_in_world = rotation * point_in_cam + translation; translation is the camera centre.
// Kept as a unit quaternion plus translation in double precision, the form of pose files.
struct Pose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // world_from_cam, unit norm
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         // camera centre in world

  static Pose FromMatrix(const Eigen::Matrix4d& world_from_cam) {
    Pose pose;
    pose.rotation = Eigen::Quaterniond(Eigen::Matrix3d(world_from_cam.topLeftCorner<3, 3>()));
    pose.rotation.normalize();
    pose.translation = world_from_cam.topRightCorner<3, 1>();
    return pose;
  }
  Eigen::Isometry3d WorldFromCam() const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = rotation.toRotationMatrix();
    t.translation() = translation;
    return t;
  }
  Eigen::Matrix4d Matrix() const { return WorldFromCam().matrix(); }
  // The inverse transform (world-to-camera if this is camera-to-world, and back).
  Pose Inverse() const {
    Pose inv;
    inv.rotation = rotation.conjugate();
    inv.translation = -(inv.rotation * translation);
    return inv;
  }
};

}  // namespace rio10
