#include "metrics/pose_novelty.h"

#include "metrics/pose_novelty_rows.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace rio10 {
namespace {

// A room-like depth map: a slanted wall with a box in front and a hole (no depth).
DepthImage RoomDepth(int w, int h) {
  DepthImage depth(w, h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      double d_mm = 2500 + 3.0 * c - 1.5 * r + 80 * std::sin(c * 0.05) * std::cos(r * 0.03);
      if (c > w / 4 && c < w / 2 && r > h / 3 && r < 2 * h / 3) d_mm = 1200;
      if (c > 3 * w / 4 && r < h / 5) d_mm = 0;
      depth.at(c, r) = static_cast<std::uint16_t>(std::lround(d_mm));
    }
  return depth;
}

Intrinsics Camera(int w, int h) { return {0.9 * w, 0.9 * w, 0.5 * w - 0.3, 0.5 * h + 0.7, w, h}; }

Pose Perturbed(const Pose& base, double angle_rad, double shift_m, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  axis.normalize();
  Pose p = base;
  p.rotation =
      (base.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, axis))).normalized();
  p.translation = base.translation + shift_m * Eigen::Vector3d(n(rng), n(rng), n(rng));
  return p;
}

std::vector<Pose> TrainingPoses(const Pose& query, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Pose> poses;
  for (int j = 0; j < count; ++j) {
    // A spread like a real training scan: a few close views, many far or turned away.
    const double scale = j % 5 == 0 ? 0.05 : j % 5 == 1 ? 0.3 : 1.5;
    poses.push_back(Perturbed(query, scale * u(rng) * 3.0, scale * u(rng), rng));
  }
  return poses;
}

TEST(PoseNovelty, EqualsBruteForceExactlyOnASmallScene) {
  const DepthImage depth = RoomDepth(160, 120);
  // Intrinsics for the full 540-wide image: exercises the scaling DCRE applies.
  const Intrinsics k = Camera(160, 120).ScaledTo(540, 405);
  Pose query;
  query.translation = {0.3, -1.2, 1.4};
  query.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const std::vector<Pose> training = TrainingPoses(query, 50, seed);
    PoseNoveltyStats stats;
    const double pruned = PoseNoveltyPx(depth, k, query, training, {}, &stats).value();
    const double brute = PoseNoveltyBruteForcePx(depth, k, query, training).value();
    EXPECT_EQ(pruned, brute) << seed;
    EXPECT_GT(brute, 0.0);
    EXPECT_EQ(stats.candidates, 50);
    EXPECT_EQ(stats.pruned_by_coarse_bound + stats.pruned_by_fine_bound + stats.summed, 50);
    EXPECT_GE(stats.best_index, 0);
    // The minimiser it reports really attains the value.
    const double at_best =
        Dcre(depth, k, query, training[static_cast<std::size_t>(stats.best_index)]).value() *
        std::sqrt(160.0 * 160 + 120 * 120);
    EXPECT_EQ(at_best, brute);
  }
}

TEST(PoseNovelty, PrunesMostCandidatesOfALargeTrainingSet) {
  const DepthImage depth = RoomDepth(270, 480);
  const Intrinsics k = Camera(270, 480);
  Pose query;
  query.translation = {1, 2, 1.5};
  const std::vector<Pose> training = TrainingPoses(query, 400, 42);
  PoseNoveltyStats stats;
  const double pruned = PoseNoveltyPx(depth, k, query, training, {}, &stats).value();
  EXPECT_EQ(pruned, PoseNoveltyBruteForcePx(depth, k, query, training).value());
  // Far and turned-away views never reach the pixel kernel.
  EXPECT_LT(stats.summed, 100);
}

TEST(PoseNovelty, IsZeroForATrainingPose) {
  const DepthImage depth = RoomDepth(120, 90);
  const Intrinsics k = Camera(120, 90);
  Pose query;
  query.translation = {0.5, 0.5, 1.0};
  query.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitY()));
  std::vector<Pose> training = TrainingPoses(query, 30, 3);
  training.push_back(query);
  const double value = PoseNoveltyPx(depth, k, query, training).value();
  EXPECT_NEAR(value, 0.0, 1e-9);
  EXPECT_EQ(value, PoseNoveltyBruteForcePx(depth, k, query, training).value());
}

TEST(PoseNovelty, TiesAndATrainingPoseEqualToTheQueryGiveTheBruteForceValue) {
  const DepthImage depth = RoomDepth(120, 90);
  const Intrinsics k = Camera(120, 90);
  Pose query;
  query.translation = {0.2, -0.4, 0.9};
  query.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()));
  std::vector<Pose> training = TrainingPoses(query, 40, 9);
  // Exact ties: every pose twice, the copies far apart in the list.
  const std::vector<Pose> copy = training;
  training.insert(training.end(), copy.begin(), copy.end());
  PoseNoveltyStats stats;
  const double brute = PoseNoveltyBruteForcePx(depth, k, query, training).value();
  EXPECT_EQ(PoseNoveltyPx(depth, k, query, training, {}, &stats).value(), brute);
  EXPECT_GE(stats.best_index, 0);
  // The query itself among them, at the end: exactly 0, found whatever the order.
  training.push_back(query);
  EXPECT_EQ(PoseNoveltyPx(depth, k, query, training, {}, &stats).value(), 0.0);
  EXPECT_EQ(stats.best_index, static_cast<std::int64_t>(training.size()) - 1);
  EXPECT_EQ(PoseNoveltyBruteForcePx(depth, k, query, training).value(), 0.0);
}

// A dense trajectory past the query (steps of 2 mm and 0.05 deg, like a 30 Hz scan): many
// poses within a few percent of the best, so the band sums and the whole-image re-sum are used.
std::vector<Pose> DenseTrajectory(const Pose& query, int count) {
  std::vector<Pose> poses;
  for (int j = 0; j < count; ++j) {
    const double s = j - count / 2;
    Pose p = query;
    p.translation += Eigen::Vector3d(0.002 * s, 0.05, 0.0005 * s);
    p.rotation = (query.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(
                                       0.0009 * s + 0.02, Eigen::Vector3d(0.1, 1, 0).normalized())))
                     .normalized();
    poses.push_back(p);
  }
  return poses;
}

TEST(PoseNovelty, EqualsBruteForceOnADenseTrajectoryWithEverySimdWidth) {
  const DepthImage depth = RoomDepth(135, 240);
  const Intrinsics k = Camera(135, 240);
  Pose query;
  query.translation = {1, 0.5, 1.2};
  const std::vector<Pose> training = DenseTrajectory(query, 200);
  const double brute = PoseNoveltyBruteForcePx(depth, k, query, training).value();
  for (const int simd : {0, 1, 2, -1}) {
    pose_novelty_internal::LimitSimdForTesting(simd);
    PoseNoveltyStats stats;
    EXPECT_EQ(PoseNoveltyPx(depth, k, query, training, {}, &stats).value(), brute) << simd;
    EXPECT_GT(stats.bands_summed, 0) << simd;
    EXPECT_GE(stats.full_sums, 1) << simd;
    EXPECT_LT(stats.full_sums, 50) << simd;
  }
  pose_novelty_internal::LimitSimdForTesting(-1);
}

TEST(PoseNovelty, BehindTheCameraOptionEqualsBruteForce) {
  const DepthImage depth = RoomDepth(160, 120);
  const Intrinsics k = Camera(160, 120);
  Pose query;
  query.translation = {0.1, 0.2, 0.3};
  // Wide spread: many training cameras see some points behind them.
  std::vector<Pose> training = TrainingPoses(query, 60, 5);
  const std::vector<Pose> dense = DenseTrajectory(query, 40);
  training.insert(training.end(), dense.begin(), dense.end());
  PoseNoveltyOptions options;
  options.dcre.behind_camera_counts_as_failure = true;
  EXPECT_EQ(PoseNoveltyPx(depth, k, query, training, options).value(),
            PoseNoveltyBruteForcePx(depth, k, query, training, options.dcre).value());
}

TEST(DisplacementRows, BandsAddUpToTheWholeImageKernel) {
  const DepthImage depth = RoomDepth(101, 77);  // widths that leave SIMD remainders
  const Intrinsics k = Camera(101, 77);
  std::mt19937 rng(4);
  Pose query;
  const Eigen::Isometry3d rel = CamHatFromCam(query, Perturbed(query, 0.2, 0.1, rng));
  const double whole = SumClampedPixelDisplacement(depth, k, rel).sum_normalized;
  for (const int simd : {0, 1, 2, -1}) {
    pose_novelty_internal::LimitSimdForTesting(simd);
    const DisplacementRows rows(depth, k, rel, {});
    double bands = 0;
    for (int row = 0; row < 77; row += 8) bands += rows.SumNormalized(row, std::min(row + 8, 77));
    EXPECT_NEAR(bands, whole, 1e-12 * whole) << simd;
    EXPECT_EQ(rows.SumNormalized(10, 10), 0.0);
  }
  pose_novelty_internal::LimitSimdForTesting(-1);
}

TEST(PoseNovelty, KnownDisplacementOfAPureShift) {
  // Constant depth 2 m, one training camera shifted 0.1 m along x: every pixel moves by
  // fx * 0.1 / 2 = 5 px (the camera moves +x, the points move -x in its image).
  const DepthImage depth(64, 48, 2000);
  const Intrinsics k{100, 100, 31.5, 23.5, 64, 48};
  Pose query;
  Pose shifted;
  shifted.translation = {0.1, 0, 0};
  const Pose training[] = {shifted};
  EXPECT_NEAR(PoseNoveltyPx(depth, k, query, training).value(), 5.0, 1e-9);
}

TEST(PoseNovelty, BadInputsAreErrors) {
  const Intrinsics k = Camera(16, 12);
  const Pose training[] = {Pose{}};
  EXPECT_FALSE(PoseNoveltyPx(DepthImage(16, 12), k, Pose{}, training).ok());  // no valid pixel
  EXPECT_FALSE(PoseNoveltyPx(DepthImage(16, 12, 1000), k, Pose{}, {}).ok());  // no training pose
  EXPECT_FALSE(PoseNoveltyBruteForcePx(DepthImage(16, 12), k, Pose{}, training).ok());
}

}  // namespace
}  // namespace rio10
