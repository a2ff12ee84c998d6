#include "metrics/dcre.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace rio10 {
namespace {

Intrinsics OfficialLikeIntrinsics() {
  // 540 x 960 camera in the range of the official intrinsics.txt.
  return Intrinsics{756.0, 756.0, 270.5, 492.3, 540, 960};
}

DepthImage Plane(int width, int height, std::uint16_t depth_mm) {
  return DepthImage(width, height, depth_mm);
}

Pose MakePose(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation) {
  Pose pose;
  pose.rotation = rotation.normalized();
  pose.translation = translation;
  return pose;
}

Pose RandomPose(std::mt19937& rng, double max_angle_rad, double max_offset_m, const Pose& around) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
  const Eigen::Quaterniond delta(Eigen::AngleAxisd(max_angle_rad * unit(rng), axis));
  return MakePose(
      around.rotation * delta,
      around.translation + max_offset_m * Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
}

DepthImage RandomDepth(std::mt19937& rng, int width, int height) {
  std::uniform_int_distribution<int> depth(500, 6000);
  std::uniform_int_distribution<int> hole(0, 9);
  DepthImage image(width, height);
  for (auto& d : image.pixels) d = hole(rng) == 0 ? 0 : static_cast<std::uint16_t>(depth(rng));
  return image;
}

// The official evaluator's arithmetic (RIO10 src/eval/main.cpp), float and all, to check the
// 1e-5 agreement with the official evaluator that docs/METRICS.md promises.
double OfficialFloatDcre(const DepthImage& depth, const Intrinsics& k540, const Pose& truth,
                         const Pose& estimate) {
  const Eigen::Matrix4f gt = truth.Matrix().cast<float>();
  const Eigen::Matrix4f pred = estimate.Matrix().cast<float>();
  const Eigen::Matrix4f pred_inv = pred.inverse();
  const float diagonal =
      std::sqrt(static_cast<float>(depth.width * depth.width + depth.height * depth.height));
  const float scale = 540.0f / depth.width;
  const double cx = static_cast<float>(k540.cx) / scale, cy = static_cast<float>(k540.cy) / scale;
  const double fx = static_cast<float>(k540.fx) / scale, fy = static_cast<float>(k540.fy) / scale;
  double sum = 0;
  unsigned valid = 0;
  for (int row = 0; row < depth.height; ++row) {
    for (int col = 0; col < depth.width; ++col) {
      const unsigned short d = depth.at(col, row);
      if (d == 0) continue;
      const Eigen::Vector4f p(((col - cx) / fx * d) / 1000.0f, ((row - cy) / fy * d) / 1000.0f,
                              d / 1000.0f, 1.0f);
      const Eigen::Vector4f q = pred_inv * gt * p;
      const Eigen::Vector2f iuv(q.x() / q.z() * fx + cx, q.y() / q.z() * fy + cy);
      const Eigen::Vector2f dcr(iuv(1) - row, iuv(0) - col);
      sum += std::fmin(dcr.norm() / diagonal, 1.0f);
      ++valid;
    }
  }
  return sum / valid;
}

TEST(Dcre, IdentityPredictionIsZero) {
  std::mt19937 rng(1);
  const DepthImage depth = RandomDepth(rng, 54, 96);
  const Pose truth = RandomPose(rng, 3.0, 2.0, Pose{});
  const auto dcre = Dcre(depth, OfficialLikeIntrinsics(), truth, truth);
  ASSERT_TRUE(dcre.ok()) << dcre.message();
  EXPECT_EQ(*dcre, 0.0);  // exactly
  // A pose equal up to rounding: zero up to rounding.
  Pose almost = truth;
  almost.rotation.coeffs() *= 1.0 + 1e-16;
  EXPECT_NEAR(*Dcre(depth, OfficialLikeIntrinsics(), truth, almost), 0.0, 1e-12);
}

TEST(Dcre, TranslationAlongXOnFrontoParallelPlane) {
  // Camera looks at a plane at Z = 2 m; the estimate sits b = 0.1 m further along x, so every
  // point shifts by fx * b / Z pixels: DCRE = fx b / Z / sqrt(W^2 + H^2).
  const double z_m = 2.0, b_m = 0.1;
  const DepthImage depth = Plane(540, 960, 2000);
  const Intrinsics k = OfficialLikeIntrinsics();
  const Pose truth = MakePose(Eigen::Quaterniond::Identity(), {0.5, -1.0, 0.25});
  const Pose estimate = MakePose(Eigen::Quaterniond::Identity(), {0.5 + b_m, -1.0, 0.25});
  const double expected = k.fx * b_m / z_m / std::sqrt(540.0 * 540.0 + 960.0 * 960.0);
  const auto dcre = Dcre(depth, k, truth, estimate);
  ASSERT_TRUE(dcre.ok());
  EXPECT_NEAR(*dcre, expected, 1e-12);
  // Rotated world frame: only the relative pose matters.
  const Eigen::Quaterniond world_rotation(
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 1, 0).normalized()));
  const Pose truth_r = MakePose(world_rotation, {3, 2, 1});
  const Pose estimate_r = MakePose(
      world_rotation, Eigen::Vector3d(3, 2, 1) + world_rotation * Eigen::Vector3d(b_m, 0, 0));
  EXPECT_NEAR(*Dcre(depth, k, truth_r, estimate_r), expected, 1e-12);
}

TEST(Dcre, SmallDepthMapScalesIntrinsicsByWidth) {
  // Same geometry at a tenth of the resolution: fx scales by 54 / 540, and so does the diagonal,
  // so DCRE is unchanged.
  const DepthImage depth = Plane(54, 96, 2000);
  const Intrinsics k = OfficialLikeIntrinsics();
  const Pose truth;
  const Pose estimate = MakePose(Eigen::Quaterniond::Identity(), {0.1, 0, 0});
  const double expected = (k.fx / 10) * 0.1 / 2.0 / std::sqrt(54.0 * 54.0 + 96.0 * 96.0);
  EXPECT_NEAR(*Dcre(depth, k, truth, estimate), expected, 1e-12);
}

TEST(Dcre, LargeDisplacementClampsToOne) {
  const DepthImage depth = Plane(54, 96, 1000);
  const Pose truth;
  const Pose estimate = MakePose(Eigen::Quaterniond::Identity(), {50, 0, 0});
  EXPECT_DOUBLE_EQ(*Dcre(depth, OfficialLikeIntrinsics(), truth, estimate), 1.0);
}

TEST(Dcre, HolesAreSkipped) {
  // Half the pixels without depth: the mean is over the valid ones only.
  DepthImage depth = Plane(54, 96, 2000);
  for (int row = 0; row < 96; row += 2) {
    for (int col = 0; col < 54; ++col) depth.at(col, row) = 0;
  }
  const Pose estimate = MakePose(Eigen::Quaterniond::Identity(), {0.1, 0, 0});
  const Intrinsics k = OfficialLikeIntrinsics();
  const double expected = (k.fx / 10) * 0.1 / 2.0 / std::sqrt(54.0 * 54.0 + 96.0 * 96.0);
  EXPECT_NEAR(*Dcre(depth, k, Pose{}, estimate), expected, 1e-12);
}

TEST(MaskedDcre, AveragesOverTheMaskedPixelsOnly) {
  // Left half at 2 m, right half at 4 m; a shift b along x moves a point by fx b / Z pixels:
  // the left mask gives fx b / 2 / diagonal, the right one half of that, the full mask the mean.
  DepthImage depth = Plane(54, 96, 2000);
  Image<std::uint8_t> left(54, 96, 0), right(54, 96, 0), all(54, 96, 1);
  for (int row = 0; row < 96; ++row) {
    for (int col = 0; col < 54; ++col) {
      if (col < 27) {
        left.at(col, row) = 1;
      } else {
        right.at(col, row) = 1;
        depth.at(col, row) = 4000;
      }
    }
  }
  const Intrinsics k = OfficialLikeIntrinsics();
  const Pose estimate = MakePose(Eigen::Quaterniond::Identity(), {0.1, 0, 0});
  const double on_left = (k.fx / 10) * 0.1 / 2.0 / std::sqrt(54.0 * 54.0 + 96.0 * 96.0);
  EXPECT_NEAR(*MaskedDcre(depth, left, k, Pose{}, estimate), on_left, 1e-12);
  EXPECT_NEAR(*MaskedDcre(depth, right, k, Pose{}, estimate), on_left / 2, 1e-12);
  EXPECT_EQ(*MaskedDcre(depth, all, k, Pose{}, estimate), *Dcre(depth, k, Pose{}, estimate));
  // A mask over holes only selects nothing; a mask of another size is refused.
  DepthImage holes = depth;
  for (int row = 0; row < 96; ++row) {
    for (int col = 0; col < 27; ++col) holes.at(col, row) = 0;
  }
  const auto none = MaskedDcre(holes, left, k, Pose{}, estimate);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("no pixel of the mask"), std::string::npos) << none.message();
  const auto wrong = MaskedDcre(depth, Image<std::uint8_t>(27, 96, 1), k, Pose{}, estimate);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("the mask is 27 x 96, the depth map 54 x 96"), std::string::npos);
}

TEST(Dcre, NoValidPixelIsAnError) {
  const DepthImage depth = Plane(54, 96, 0);
  const auto dcre = Dcre(depth, OfficialLikeIntrinsics(), Pose{}, Pose{});
  ASSERT_FALSE(dcre.ok());
  EXPECT_NE(dcre.message().find("no valid pixel"), std::string::npos);
  EXPECT_FALSE(DcreStraightforward(depth, OfficialLikeIntrinsics(), Pose{}, Pose{}).ok());
}

TEST(Dcre, DegenerateInputsAreErrors) {
  const DepthImage depth = Plane(54, 96, 1000);
  Intrinsics k = OfficialLikeIntrinsics();
  k.fx = 0;
  EXPECT_FALSE(Dcre(depth, k, Pose{}, Pose{}).ok());
  EXPECT_FALSE(Dcre(DepthImage{}, OfficialLikeIntrinsics(), Pose{}, Pose{}).ok());
}

class DcreSimd : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override { dcre_internal::LimitSimdForTesting(GetParam()); }
  void TearDown() override { dcre_internal::LimitSimdForTesting(-1); }
};

// Every code path (scalar, AVX2, AVX-512; capped to what the CPU has) against the formula.
TEST_P(DcreSimd, FastKernelAgreesWithStraightforwardFormula) {
  std::mt19937 rng(7);
  const Intrinsics k = OfficialLikeIntrinsics();
  for (int trial = 0; trial < 40; ++trial) {
    const int width = trial % 2 == 0 ? 54 : 135;  // 135: not a multiple of the lane count
    const int height = trial % 2 == 0 ? 96 : 240;
    const DepthImage depth = RandomDepth(rng, width, height);
    const Pose truth = RandomPose(rng, 3.0, 3.0, Pose{});
    // From nearly right to far off, including points behind the estimated camera.
    const double angle = trial < 20 ? 0.05 * trial : 0.3 * trial;
    const Pose estimate = RandomPose(rng, angle, 0.02 * trial, truth);
    for (const bool behind_fails : {false, true}) {
      const DcreOptions options{behind_fails};
      const double fast = *Dcre(depth, k, truth, estimate, options);
      const double reference = *DcreStraightforward(depth, k, truth, estimate, options);
      EXPECT_NEAR(fast, reference, 1e-12 * reference + 1e-15) << "trial " << trial;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllWidths, DcreSimd, ::testing::Values(0, 1, 2));

TEST(Dcre, AgreesWithOfficialFloatEvaluatorTo1e5) {
  std::mt19937 rng(11);
  const Intrinsics k = OfficialLikeIntrinsics();
  for (int trial = 0; trial < 10; ++trial) {
    const DepthImage depth = RandomDepth(rng, 270, 480);
    const Pose truth = RandomPose(rng, 3.0, 3.0, Pose{});
    const Pose estimate = RandomPose(rng, 0.02 * trial, 0.03 * trial, truth);
    const double ours = *Dcre(depth, k, truth, estimate);
    EXPECT_NEAR(ours, OfficialFloatDcre(depth, k, truth, estimate), 1e-5) << "trial " << trial;
  }
}

TEST(Dcre, BehindCameraOption) {
  // The estimate looks the other way: every point is behind it (X'z < 0).
  const DepthImage depth = Plane(54, 96, 2000);
  const Pose estimate = MakePose(
      Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY())), {0, 0, 0});
  const Intrinsics k = OfficialLikeIntrinsics();
  EXPECT_DOUBLE_EQ(*Dcre(depth, k, Pose{}, estimate, DcreOptions{true}), 1.0);
  // Default arithmetic: a point behind projects through the centre mirrored; pixel (col, row)
  // lands at (2 cx - col, ...) for x and 2 cy - row for y with this flip about y... compare to the
  // reference instead of a closed form, and check it is below 1 (so the option matters).
  const double official = *Dcre(depth, k, Pose{}, estimate);
  EXPECT_NEAR(official, *DcreStraightforward(depth, k, Pose{}, estimate), 1e-12);
  EXPECT_LT(official, 1.0);
}

TEST(SumClampedPixelDisplacement, SumsPixelsAndStopsEarly) {
  const DepthImage depth = Plane(54, 96, 2000);
  const Intrinsics k = OfficialLikeIntrinsics().ScaledTo(54, 96);
  const Pose estimate = MakePose(Eigen::Quaterniond::Identity(), {0.1, 0, 0});
  const Eigen::Isometry3d relative = CamHatFromCam(Pose{}, estimate);
  const double shift_px = k.fx * 0.1 / 2.0;
  const DisplacementSum full = SumClampedPixelDisplacement(depth, k, relative);
  EXPECT_EQ(full.valid_pixels, 54 * 96);
  EXPECT_NEAR(full.sum_px(), shift_px * 54 * 96, 1e-8);
  EXPECT_FALSE(full.stopped_early);
  // Bound reached after 10 rows: stops after row 10 (11 rows summed), reporting a partial sum.
  const DisplacementSum partial =
      SumClampedPixelDisplacement(depth, k, relative, {}, shift_px * 54 * 10.5);
  EXPECT_TRUE(partial.stopped_early);
  EXPECT_EQ(partial.valid_pixels, 54 * 11);
  EXPECT_GT(partial.sum_px(), shift_px * 54 * 10.5);
}

}  // namespace
}  // namespace rio10
