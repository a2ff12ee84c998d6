// Dual-quaternion blending with answers known in closed form.
#include "metrics/dual_quaternion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "metrics/pose_error.h"

namespace rio10 {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

Pose RotatedAbout(const Eigen::Vector3d& axis, double angle_deg, const Eigen::Vector3d& t) {
  Pose pose;
  pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle_deg * kDeg, axis.normalized()));
  pose.translation = t;
  return pose;
}

TEST(DualQuaternion, RoundTripsAPose) {
  const Pose pose = RotatedAbout({1, 2, 3}, 70, {0.5, -1.5, 2});
  const Pose back = DualQuaternion::FromPose(pose).ToPose();
  EXPECT_LT(RotationErrorDeg(pose.rotation, back.rotation), 1e-9);
  EXPECT_LT((back.translation - pose.translation).norm(), 1e-12);
}

TEST(DualQuaternion, PlusAndMinusAboutOneAxisBlendToTheMiddle) {
  const Eigen::Vector3d axis(0, 0, 1), t(1, 2, 3);
  const Pose blend = BlendPoses({RotatedAbout(axis, 20, t), RotatedAbout(axis, -20, t)});
  EXPECT_LT(RotationErrorDeg(Eigen::Quaterniond::Identity(), blend.rotation), 1e-9);
  EXPECT_LT((blend.translation - t).norm(), 1e-12);
  // 10 and 30 degrees about x blend to 20 degrees.
  const Pose mid = BlendPoses({RotatedAbout({1, 0, 0}, 10, t), RotatedAbout({1, 0, 0}, 30, t)});
  EXPECT_LT(RotationErrorDeg(RotatedAbout({1, 0, 0}, 20, t).rotation, mid.rotation), 1e-9);
}

TEST(DualQuaternion, EqualRotationsAverageTheTranslations) {
  const Eigen::Vector3d axis(0.3, -1, 0.2);
  const Pose blend =
      BlendPoses({RotatedAbout(axis, 40, {0, 0, 0}), RotatedAbout(axis, 40, {1, 0, 0}),
                  RotatedAbout(axis, 40, {2, 3, -3})});
  EXPECT_LT(
      RotationErrorDeg(RotatedAbout(axis, 40, Eigen::Vector3d::Zero()).rotation, blend.rotation),
      1e-9);
  EXPECT_LT((blend.translation - Eigen::Vector3d(1, 1, -1)).norm(), 1e-12);
}

TEST(DualQuaternion, TheSignOfAQuaternionDoesNotMatter) {
  const Eigen::Vector3d axis(0, 1, 0);
  Pose a = RotatedAbout(axis, 20, {0, 0, 0});
  Pose b = RotatedAbout(axis, -20, {2, 0, 0});
  Pose b_flipped = b;
  b_flipped.rotation.coeffs() *= -1;  // the same rotation
  const Pose blend = BlendPoses({a, b});
  const Pose flipped = BlendPoses({a, b_flipped});
  EXPECT_LT(RotationErrorDeg(blend.rotation, flipped.rotation), 1e-9);
  EXPECT_LT((blend.translation - flipped.translation).norm(), 1e-12);
  EXPECT_LT(RotationErrorDeg(Eigen::Quaterniond::Identity(), flipped.rotation), 1e-9);
  // Without the alignment the sum of a and -b would be far from both.
  EXPECT_LT(std::abs(flipped.translation.y()), 1e-12);
}

TEST(DualQuaternion, OnePoseBlendsToItselfExactly) {
  const Pose pose = RotatedAbout({1, 1, 0}, 33, {0.1, 0.2, 0.3});
  const Pose blend = BlendPoses({pose});
  EXPECT_EQ(blend.rotation.coeffs(), pose.rotation.coeffs());
  EXPECT_EQ(blend.translation, pose.translation);
}

}  // namespace
}  // namespace rio10
