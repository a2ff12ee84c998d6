// Structure-based re-localization baseline (docs/SYNTHETIC.md "Baselines"): ORB features
// (OpenCV) of every training frame are lifted to 3D world points with the frame's rendered
// depth and pose; a query's ORB features are matched (brute force Hamming, Lowe ratio test) to
// those of its most similar training frames (eval/baselines/baseline_retrieval.h), and the pose comes
// from PnP + RANSAC (OpenCV solvePnPRansac, P3P minimal solver, then Levenberg-Marquardt on the
// inliers). Too few inliers: no prediction for that frame.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "eval/baselines/baseline_retrieval.h"
#include "eval/dataset/dataset.h"
#include "metrics/camera.h"
#include "metrics/base/expected.h"
#include "metrics/base/image.h"

namespace rio10 {

struct PnpOptions {
  int orb_features = 1500;
  int retrieved_frames = 3;      // training frames matched per query
  double ratio = 0.8;            // Lowe ratio test
  double reprojection_px = 6.0;  // RANSAC inlier threshold at 540 px width (scaled)
  int ransac_iterations = 2000;
  int min_inliers = 20;
};

// ORB keypoints of one training frame that have depth, with their world points.
struct PnpFrameFeatures {
  cv::Mat descriptors;                        // N x 32 bytes
  std::vector<Eigen::Vector3d> points_world;  // N
};

// Keypoints of `color` with a valid depth (depth image of any size; pixels scale by
// depth_width / color_width), lifted with `intrinsics` (of the 540-wide image) and the pose.
PnpFrameFeatures ExtractTrainingFeatures(const ColorImage& color, const DepthImage& depth_mm,
                                         const Intrinsics& intrinsics, const Pose& world_from_cam,
                                         const PnpOptions& options);

// The camera pose of `color` from 2D-3D matches against the given training frames, or nullopt
// when RANSAC finds fewer than min_inliers inliers.
std::optional<Pose> LocalizePnp(const ColorImage& color, const Intrinsics& intrinsics,
                                const std::vector<const PnpFrameFeatures*>& training,
                                const PnpOptions& options);

}  // namespace rio10
