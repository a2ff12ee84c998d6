#include "render/ray_trace.h"

#include <stdexcept>

namespace rio10::ray_trace {

RayCamera MakeRayCamera(const Intrinsics& k, const Pose& world_from_cam, double near_m,
                        double far_m) {
  if (!(k.fx > 0) || !(k.fy > 0) || k.width_px <= 0 || k.height_px <= 0) {
    throw std::invalid_argument("RenderScene: focal lengths and image size must be positive");
  }
  if (!(near_m >= 0) || !(far_m > near_m)) {
    throw std::invalid_argument("RenderScene: need 0 <= near_m < far_m");
  }
  const Eigen::Matrix3d r = world_from_cam.rotation.normalized().toRotationMatrix();
  // Camera direction ((col - cx) / fx, (row - cy) / fy, 1) rotated into the world.
  const Eigen::Vector3d d_col = r.col(0) / k.fx;
  const Eigen::Vector3d d_row = r.col(1) / k.fy;
  const Eigen::Vector3d d_base = r.col(2) - r.col(0) * (k.cx / k.fx) - r.col(1) * (k.cy / k.fy);
  RayCamera cam{};
  for (int i = 0; i < 3; ++i) {
    cam.org[i] = static_cast<float>(world_from_cam.translation[i]);
    cam.dir_col[i] = static_cast<float>(d_col[i]);
    cam.dir_row[i] = static_cast<float>(d_row[i]);
    cam.dir_base[i] = static_cast<float>(d_base[i]);
  }
  cam.near_m = static_cast<float>(near_m);
  cam.far_m = static_cast<float>(far_m);
  return cam;
}

}  // namespace rio10::ray_trace
