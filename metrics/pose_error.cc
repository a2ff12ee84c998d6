#include "metrics/pose_error.h"

#include <cmath>
#include <numbers>

namespace rio10 {

double TranslationErrorM(const Pose& truth, const Pose& estimate) {
  return (estimate.translation - truth.translation).norm();
}

double RotationErrorDeg(const Eigen::Quaterniond& truth, const Eigen::Quaterniond& estimate) {
  const Eigen::Quaterniond relative = truth.normalized().conjugate() * estimate.normalized();
  const double angle_rad = 2.0 * std::atan2(relative.vec().norm(), std::abs(relative.w()));
  return angle_rad * 180.0 / std::numbers::pi;
}

PoseError ComputePoseError(const Pose& truth, const Pose& estimate) {
  return {TranslationErrorM(truth, estimate), RotationErrorDeg(truth.rotation, estimate.rotation)};
}

}  // namespace rio10
