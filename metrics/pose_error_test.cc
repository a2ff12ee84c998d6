#include "metrics/pose_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace rio10 {
namespace {

Pose MakePose(const Eigen::AngleAxisd& rotation, const Eigen::Vector3d& translation) {
  Pose pose;
  pose.rotation = Eigen::Quaterniond(rotation);
  pose.translation = translation;
  return pose;
}

TEST(PoseError, IdentityIsZero) {
  const Pose pose = MakePose(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()),
                             Eigen::Vector3d(1, -2, 0.5));
  const PoseError error = ComputePoseError(pose, pose);
  EXPECT_EQ(error.dt_m, 0.0);
  EXPECT_EQ(error.dr_deg, 0.0);
}

TEST(PoseError, KnownTranslationAndRotation) {
  const Pose truth = MakePose(Eigen::AngleAxisd(0, Eigen::Vector3d::UnitZ()), {1, 1, 1});
  const Pose estimate =
      MakePose(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()), {4, 5, 1});
  const PoseError error = ComputePoseError(truth, estimate);
  EXPECT_DOUBLE_EQ(error.dt_m, 5.0);  // 3-4-5 triangle
  EXPECT_NEAR(error.dr_deg, 90.0, 1e-12);
}

TEST(PoseError, SignOfQuaternionDoesNotMatter) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_NEAR(RotationErrorDeg(q, minus_q), 0.0, 1e-12);
  const Eigen::Quaterniond r(Eigen::AngleAxisd(0.3 + 0.1, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(RotationErrorDeg(minus_q, r), 0.1 * 180 / std::numbers::pi, 1e-10);
}

TEST(PoseError, AccurateForTinyAngles) {
  // acos(|<q, q^>|) would return 0 or a value off by ~1e-8 rad here.
  const double angle_rad = 1e-9;
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond estimate =
      truth * Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(RotationErrorDeg(truth, estimate), angle_rad * 180 / std::numbers::pi, 1e-15);
}

TEST(PoseError, HalfTurnIs180AndUnnormalisedInputIsNormalised) {
  const Eigen::Quaterniond truth(2, 0, 0, 0);     // identity, norm 2
  const Eigen::Quaterniond estimate(0, 0, 0, 3);  // 180 deg about z, norm 3
  EXPECT_NEAR(RotationErrorDeg(truth, estimate), 180.0, 1e-12);
}

}  // namespace
}  // namespace rio10
