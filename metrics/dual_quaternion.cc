#include "metrics/dual_quaternion.h"

#include <stdexcept>

namespace rio10 {
namespace {

Eigen::Quaterniond Scaled(const Eigen::Quaterniond& q, double s) {
  return Eigen::Quaterniond(q.coeffs() * s);
}

}  // namespace

DualQuaternion DualQuaternion::FromPose(const Pose& pose) {
  DualQuaternion dq;
  dq.real = pose.rotation.normalized();
  const Eigen::Quaterniond t(0, pose.translation.x(), pose.translation.y(), pose.translation.z());
  dq.dual = Scaled(t * dq.real, 0.5);
  return dq;
}

Pose DualQuaternion::ToPose() const {
  const double norm = real.norm();
  const Eigen::Quaterniond r = Scaled(real, 1 / norm);
  const Eigen::Quaterniond d = Scaled(dual, 1 / norm);
  Pose pose;
  pose.rotation = r;
  pose.translation = 2 * (d * r.conjugate()).vec();
  return pose;
}

Pose BlendPoses(const std::vector<Pose>& poses) {
  if (poses.empty()) throw std::invalid_argument("BlendPoses: no pose to blend");
  if (poses.size() == 1) return poses.front();  // the blend of one pose: itself, no round-off
  const double weight = 1.0 / static_cast<double>(poses.size());
  const DualQuaternion first = DualQuaternion::FromPose(poses.front());
  Eigen::Vector4d real = Eigen::Vector4d::Zero();
  Eigen::Vector4d dual = Eigen::Vector4d::Zero();
  for (const Pose& pose : poses) {
    const DualQuaternion dq = DualQuaternion::FromPose(pose);
    const double sign = dq.real.coeffs().dot(first.real.coeffs()) < 0 ? -1.0 : 1.0;
    real += sign * weight * dq.real.coeffs();
    dual += sign * weight * dq.dual.coeffs();
  }
  DualQuaternion sum;
  sum.real = Eigen::Quaterniond(real);  // coeffs order x y z w on both sides
  sum.dual = Eigen::Quaterniond(dual);
  return sum.ToPose();
}

}  // namespace rio10
