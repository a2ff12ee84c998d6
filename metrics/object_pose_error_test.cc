#include "metrics/object_pose_error.h"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

namespace rio10 {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A rigid transform that turns by angle_deg about `axis` through `centre`, then shifts.
Eigen::Matrix4d TurnAbout(const Eigen::Vector3d& axis, double angle_deg,
                          const Eigen::Vector3d& centre,
                          const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle_deg * kDeg, axis.normalized()).matrix();
  m.topLeftCorner<3, 3>() = r;
  m.topRightCorner<3, 1>() = centre - r * centre + shift;
  return m;
}

const Eigen::Vector3d kCentre(1.5, -2.0, 0.4);

// The truth: the object moved 0.3 m along x and turned 30 degrees about its up axis.
Eigen::Matrix4d Truth() {
  return TurnAbout(Eigen::Vector3d::UnitZ(), 30, kCentre, Eigen::Vector3d(0.3, 0, 0));
}

ObjectPoseError ErrorOf(const Eigen::Matrix4d& predicted, ObjectSymmetry symmetry) {
  const std::vector<Eigen::Matrix4d> truths = {Truth()};
  return SymmetryAwareObjectError(predicted, truths, kCentre, symmetry);
}

TEST(RotationAngleDeg, KnownAngles) {
  const Eigen::Matrix3d a = Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  EXPECT_NEAR(RotationAngleDeg(a, a), 0.0, 1e-6);
  const Eigen::Matrix3d b = a * Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitY()).matrix();
  EXPECT_NEAR(RotationAngleDeg(a, b), 40.0, 1e-9);
  const Eigen::Matrix3d c = a * Eigen::AngleAxisd(180 * kDeg, Eigen::Vector3d::UnitX()).matrix();
  EXPECT_NEAR(RotationAngleDeg(a, c), 180.0, 1e-6);
}

TEST(SymmetryAwareObjectError, ExactPredictionHasNoError) {
  const ObjectPoseError error = ErrorOf(Truth(), ObjectSymmetry::kNone);
  EXPECT_NEAR(error.rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(error.translation_m, 0.0, 1e-12);
}

TEST(SymmetryAwareObjectError, FourFoldBoxTurned90AboutZIsCorrect) {
  // The prediction is the truth followed by a quarter turn about the object's vertical axis.
  const Eigen::Vector3d moved_centre = (Truth() * kCentre.homogeneous()).head<3>();
  const Eigen::Matrix4d predicted = TurnAbout(Eigen::Vector3d::UnitZ(), 90, moved_centre) * Truth();
  EXPECT_NEAR(ErrorOf(predicted, ObjectSymmetry::kFourFold).rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(ErrorOf(predicted, ObjectSymmetry::kFourFold).translation_m, 0.0, 1e-12);
  EXPECT_NEAR(ErrorOf(predicted, ObjectSymmetry::kNone).rotation_deg, 90.0, 1e-9);
}

TEST(SymmetryAwareObjectError, TwoFold180IsCorrectBut90IsNot) {
  const Eigen::Vector3d moved_centre = (Truth() * kCentre.homogeneous()).head<3>();
  const Eigen::Matrix4d turned_180 =
      TurnAbout(Eigen::Vector3d::UnitZ(), 180, moved_centre) * Truth();
  const Eigen::Matrix4d turned_90 = TurnAbout(Eigen::Vector3d::UnitZ(), 90, moved_centre) * Truth();
  EXPECT_NEAR(ErrorOf(turned_180, ObjectSymmetry::kTwoFold).rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(ErrorOf(turned_90, ObjectSymmetry::kTwoFold).rotation_deg, 90.0, 1e-9);
  EXPECT_NEAR(ErrorOf(turned_180, ObjectSymmetry::kNone).rotation_deg, 180.0, 1e-6);
}

TEST(SymmetryAwareObjectError, RotationalSymmetryCountsOnlyTheTilt) {
  const Eigen::Vector3d moved_centre = (Truth() * kCentre.homogeneous()).head<3>();
  const Eigen::Matrix4d spun = TurnAbout(Eigen::Vector3d::UnitZ(), 73, moved_centre) * Truth();
  EXPECT_NEAR(ErrorOf(spun, ObjectSymmetry::kRotational).rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(ErrorOf(spun, ObjectSymmetry::kRotational).translation_m, 0.0, 1e-12);
  // Tilted 5 degrees about a horizontal axis, then also spun: the error is the tilt alone.
  const Eigen::Matrix4d tilted = TurnAbout(Eigen::Vector3d::UnitX(), 5, moved_centre) * spun;
  EXPECT_NEAR(ErrorOf(tilted, ObjectSymmetry::kRotational).rotation_deg, 5.0, 1e-9);
  EXPECT_NEAR(ErrorOf(tilted, ObjectSymmetry::kRotational).translation_m, 0.0, 1e-12);
}

TEST(SymmetryAwareObjectError, TranslationIsTheDistanceOfTheMovedCentres) {
  Eigen::Matrix4d predicted = Truth();
  predicted(0, 3) += 0.03;
  predicted(2, 3) -= 0.04;
  EXPECT_NEAR(ErrorOf(predicted, ObjectSymmetry::kNone).translation_m, 0.05, 1e-12);
  // Turning about a point other than the centre moves the centre too: 90 deg about a vertical
  // axis 1 m away from the moved centre shifts it by sqrt(2) m.
  const Eigen::Vector3d moved_centre = (Truth() * kCentre.homogeneous()).head<3>();
  const Eigen::Matrix4d off_axis =
      TurnAbout(Eigen::Vector3d::UnitZ(), 90, moved_centre + Eigen::Vector3d(1, 0, 0)) * Truth();
  const ObjectPoseError error = ErrorOf(off_axis, ObjectSymmetry::kFourFold);
  EXPECT_NEAR(error.translation_m, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(error.rotation_deg, 0.0, 1e-6);
}

TEST(SymmetryAwareObjectError, LookAlikeTruthIsChosenWhenItFitsBetter) {
  // Two look-alikes: truth 0 is the instance's own, truth 1 the pose of its twin.
  const Eigen::Matrix4d own = Truth();
  const Eigen::Matrix4d twin =
      TurnAbout(Eigen::Vector3d::UnitZ(), -50, kCentre, Eigen::Vector3d(-1, 2, 0));
  const std::vector<Eigen::Matrix4d> truths = {own, twin};
  const ObjectPoseError at_twin =
      SymmetryAwareObjectError(twin, truths, kCentre, ObjectSymmetry::kNone);
  EXPECT_EQ(at_twin.truth_index, 1);
  EXPECT_NEAR(at_twin.rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(at_twin.translation_m, 0.0, 1e-12);
  const ObjectPoseError at_own =
      SymmetryAwareObjectError(own, truths, kCentre, ObjectSymmetry::kNone);
  EXPECT_EQ(at_own.truth_index, 0);
}

TEST(SymmetryAwareObjectError, ChoosesByTheNormalisedWorseOfTheTwoErrors) {
  // Truth 0: 0.05 m off, 15 deg off (worse = 1.5). Truth 1: 0.12 m off, 0 deg (worse = 1.2).
  const Eigen::Matrix4d predicted = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d first = TurnAbout(Eigen::Vector3d::UnitZ(), 15, kCentre);
  first(0, 3) += 0.05;
  Eigen::Matrix4d second = Eigen::Matrix4d::Identity();
  second(1, 3) = 0.12;
  const std::vector<Eigen::Matrix4d> truths = {first, second};
  const ObjectPoseError error =
      SymmetryAwareObjectError(predicted, truths, kCentre, ObjectSymmetry::kNone);
  EXPECT_EQ(error.truth_index, 1);
  EXPECT_NEAR(error.translation_m, 0.12, 1e-12);
}

TEST(ObjectSymmetry, CodesMapOneToOne) {
  for (int code = 0; code <= 3; ++code) {
    ASSERT_TRUE(ObjectSymmetryFromCode(code).has_value());
    EXPECT_EQ(ObjectSymmetryCode(*ObjectSymmetryFromCode(code)), code);
  }
  EXPECT_FALSE(ObjectSymmetryFromCode(4).has_value());
  EXPECT_FALSE(ObjectSymmetryFromCode(-1).has_value());
  EXPECT_EQ(ObjectSymmetryFoldCount(ObjectSymmetry::kFourFold), 4);
  EXPECT_EQ(ObjectSymmetryName(ObjectSymmetry::kRotational), "rotational");
}

}  // namespace
}  // namespace rio10
