// Sequence refinement against windows worked out by hand: the window at the sequence start,
// greedy clusters, ties, frames without a pose, the motion mapping.
#include "metrics/sequence_refinement.h"

#include <gtest/gtest.h>

#include <numbers>

#include "metrics/pose_error.h"

namespace rio10 {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

Pose At(double x, double angle_deg = 0) {
  Pose pose;
  pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle_deg * kDeg, Eigen::Vector3d::UnitZ()));
  pose.translation = {x, 0, 0};
  return pose;
}

// Frames 0..n-1 with identity tracking: mapped poses equal the predictions, so a window's
// clusters can be read off the x values.
std::vector<SequenceFrame> StillCamera(const std::vector<std::optional<double>>& x) {
  std::vector<SequenceFrame> frames;
  for (std::size_t i = 0; i < x.size(); ++i) {
    SequenceFrame f;
    f.index = static_cast<int>(i);
    f.tracking = Pose();
    if (x[i]) f.prediction = At(*x[i]);
    frames.push_back(f);
  }
  return frames;
}

double X(const RefinedFrame& f) { return f.pose->translation.x(); }

TEST(SequenceRefinement, MapIntoFrameUndoesTheKnownMotion) {
  // A relocalizer whose world is the tracking world moved by G: perfect poses are G * w_T_t,
  // and each maps into frame i as G * w_T_i.
  Pose g;
  g.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  g.translation = {1, -2, 0.5};
  Pose w_t, w_i;
  w_t.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  w_t.translation = {0.2, 0.1, 0};
  w_i.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()));
  w_i.translation = {-0.3, 0.4, 1};
  const Pose reloc_t = Pose::FromMatrix(g.Matrix() * w_t.Matrix());
  const Pose expected = Pose::FromMatrix(g.Matrix() * w_i.Matrix());
  const Pose mapped = MapIntoFrame(reloc_t, w_t, w_i);
  EXPECT_LT(RotationErrorDeg(expected.rotation, mapped.rotation), 1e-9);
  EXPECT_LT((mapped.translation - expected.translation).norm(), 1e-12);
}

TEST(SequenceRefinement, TheWindowAtTheSequenceStartIsShorter) {
  // Length 3: frame 0 sees only itself, frame 1 frames 0-1, frame 3 frames 1-3.
  const auto refined = RefineSequence(StillCamera({0.0, 0.02, 0.04, 0.06}), 3);
  ASSERT_EQ(refined.size(), 4u);
  EXPECT_EQ(refined[0].window_poses, 1u);
  EXPECT_DOUBLE_EQ(X(refined[0]), 0.0);
  EXPECT_EQ(refined[1].window_poses, 2u);
  EXPECT_NEAR(X(refined[1]), 0.01, 1e-12);
  EXPECT_EQ(refined[3].window_poses, 3u);
  EXPECT_NEAR(X(refined[3]), 0.04, 1e-12);  // (0.02 + 0.04 + 0.06) / 3
}

TEST(SequenceRefinement, APoseJoinsTheFirstClusterWithAnyClosePose) {
  // 0 opens A, 0.08 opens B (0.08 m from 0), 0.04 is close to both: joins A (the first),
  // 0.11 is close to 0.08 only: joins B. A = {0, 0.04}, B = {0.08, 0.11}: a tie, A wins.
  const auto refined = RefineSequence(StillCamera({0.0, 0.08, 0.04, 0.11}), 4);
  EXPECT_EQ(refined[3].cluster_size, 2u);
  EXPECT_NEAR(X(refined[3]), 0.02, 1e-12);
  const auto clusters = ClusterPoses({At(0), At(0.08), At(0.04), At(0.11)});
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0], (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(clusters[1], (std::vector<std::size_t>{1, 3}));
}

TEST(SequenceRefinement, TheLargestClusterWinsAndChainsGrowIt) {
  // 1.0 alone; 0, 0.04, 0.08 chain into one cluster (0.08 is 0.04 from 0.04).
  const auto refined = RefineSequence(StillCamera({1.0, 0.0, 0.04, 0.08}), 10);
  EXPECT_EQ(refined[3].cluster_size, 3u);
  EXPECT_NEAR(X(refined[3]), 0.04, 1e-12);
  // Frame 1's window is {1.0, 0}: a tie of two singletons, the earliest (1.0) wins.
  EXPECT_NEAR(X(refined[1]), 1.0, 1e-12);
}

TEST(SequenceRefinement, ThresholdsAreStrictInRotationAndTranslation) {
  EXPECT_EQ(ClusterPoses({At(0), At(0.05)}).size(), 2u);  // 5 cm is not close
  EXPECT_EQ(ClusterPoses({At(0), At(0.049)}).size(), 1u);
  EXPECT_EQ(ClusterPoses({At(0, 0), At(0, 5.01)}).size(), 2u);
  EXPECT_EQ(ClusterPoses({At(0, 0), At(0, 4.99)}).size(), 1u);
  EXPECT_EQ(ClusterPoses({At(0, 0), At(0.06, 1)}).size(), 2u);  // both must hold
  EXPECT_NEAR(RotationSeparationDeg(At(0, 10), At(0, -20)), 30, 1e-9);
}

TEST(SequenceRefinement, FramesWithoutAPose) {
  // Frame 1 has no prediction (NaN in the file): it gets the blend of its window; frame 0's
  // window has no pose at all (no prediction): it stays unpredicted.
  const auto refined = RefineSequence(StillCamera({std::nullopt, std::nullopt, 0.02, 0.0}), 2);
  EXPECT_FALSE(refined[0].pose.has_value());
  EXPECT_FALSE(refined[1].pose.has_value());
  EXPECT_NEAR(X(refined[2]), 0.02, 1e-12);
  EXPECT_NEAR(X(refined[3]), 0.01, 1e-12);
  const auto filled = RefineSequence(StillCamera({0.0, std::nullopt}), 2);
  ASSERT_TRUE(filled[1].pose.has_value());
  EXPECT_NEAR(X(filled[1]), 0.0, 1e-12);
  EXPECT_EQ(filled[1].window_poses, 1u);
}

TEST(SequenceRefinement, AFrameWithoutTrackingKeepsItsPredictionAndLendsNothing) {
  auto frames = StillCamera({0.0, 0.02, 0.04});
  frames[1].tracking.reset();
  const auto refined = RefineSequence(frames, 3);
  EXPECT_EQ(refined[1].window_poses, 0u);
  EXPECT_DOUBLE_EQ(X(refined[1]), 0.02);   // its own
  EXPECT_EQ(refined[2].window_poses, 2u);  // frames 0 and 2
  EXPECT_NEAR(X(refined[2]), 0.02, 1e-12);
}

TEST(SequenceRefinement, TheWindowCountsFrameIndicesNotListedFrames) {
  // Indices 0, 5, 6 with length 3: frame 5's window is indices 3..5 (frame 0 is outside).
  std::vector<SequenceFrame> frames = StillCamera({0.3, 0.0, 0.02});
  frames[1].index = 5;
  frames[2].index = 6;
  const auto refined = RefineSequence(frames, 3);
  EXPECT_EQ(refined[1].window_poses, 1u);
  EXPECT_EQ(refined[2].window_poses, 2u);
  EXPECT_NEAR(X(refined[2]), 0.01, 1e-12);
}

TEST(SequenceRefinement, MovingCameraWithPerfectPosesStaysPerfect) {
  // Tracking moves 3 cm and 2 deg per frame; the relocalizer's world is shifted by G. Every
  // refined pose must equal G * w_T_i.
  Pose g;
  g.translation = {5, 0, 0};
  std::vector<SequenceFrame> frames;
  for (int i = 0; i < 8; ++i) {
    SequenceFrame f;
    f.index = i;
    f.tracking = At(0.03 * i, 2.0 * i);
    f.prediction = Pose::FromMatrix(g.Matrix() * f.tracking->Matrix());
    frames.push_back(f);
  }
  const auto refined = RefineSequence(frames, 5);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(refined[i].cluster_size, static_cast<std::size_t>(std::min(i + 1, 5))) << i;
    EXPECT_LT((refined[i].pose->translation - frames[i].prediction->translation).norm(), 1e-9);
    EXPECT_LT(RotationErrorDeg(frames[i].prediction->rotation, refined[i].pose->rotation), 1e-7);
  }
}

TEST(SequenceRefinement, LengthOneReproducesThePredictionsExactly) {
  auto frames = StillCamera({0.0, std::nullopt, 0.7});
  frames[2].prediction->rotation = Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5);
  const auto refined = RefineSequence(frames, 1);
  EXPECT_EQ(refined[0].pose->translation, frames[0].prediction->translation);
  EXPECT_FALSE(refined[1].pose.has_value());
  EXPECT_EQ(refined[2].pose->rotation.coeffs(), frames[2].prediction->rotation.coeffs());
}

}  // namespace
}  // namespace rio10
