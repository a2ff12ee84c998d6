#include "eval/baselines/baseline_pnp.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace rio10 {
namespace {

cv::Mat Grey(const ColorImage& color) {
  const cv::Mat rgb(color.height, color.width, CV_8UC3, const_cast<Rgb8*>(color.pixels.data()));
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  return grey;
}

void DetectOrb(const ColorImage& color, const PnpOptions& options,
               std::vector<cv::KeyPoint>& keypoints, cv::Mat& descriptors) {
  // A fixed-size ORB per call: cv::ORB objects are not safe to share between threads.
  cv::Ptr<cv::ORB> orb = cv::ORB::create(options.orb_features);
  orb->detectAndCompute(Grey(color), cv::noArray(), keypoints, descriptors);
}

}  // namespace

PnpFrameFeatures ExtractTrainingFeatures(const ColorImage& color, const DepthImage& depth_mm,
                                         const Intrinsics& intrinsics, const Pose& world_from_cam,
                                         const PnpOptions& options) {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  DetectOrb(color, options, keypoints, descriptors);
  PnpFrameFeatures out;
  if (keypoints.empty() || depth_mm.empty()) return out;
  const Intrinsics depth_camera = intrinsics.ScaledTo(depth_mm.width, depth_mm.height);
  const double to_depth = static_cast<double>(depth_mm.width) / color.width;
  const Eigen::Isometry3d world_from_cam_t = world_from_cam.WorldFromCam();
  std::vector<int> kept;
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const int col = static_cast<int>(std::lround(keypoints[i].pt.x * to_depth));
    const int row = static_cast<int>(std::lround(keypoints[i].pt.y * to_depth));
    if (col < 0 || row < 0 || col >= depth_mm.width || row >= depth_mm.height) continue;
    const std::uint16_t d = depth_mm.at(col, row);
    if (d == 0) continue;
    // Back-project at the keypoint's sub-pixel position in the depth image.
    const Eigen::Vector3d p_cam = depth_camera.BackProject(
        keypoints[i].pt.x * to_depth, keypoints[i].pt.y * to_depth, d / 1000.0);
    out.points_world.push_back(world_from_cam_t * p_cam);
    kept.push_back(static_cast<int>(i));
  }
  out.descriptors = cv::Mat(static_cast<int>(kept.size()), descriptors.cols, descriptors.type());
  for (std::size_t k = 0; k < kept.size(); ++k)
    descriptors.row(kept[k]).copyTo(out.descriptors.row(static_cast<int>(k)));
  return out;
}

std::optional<Pose> LocalizePnp(const ColorImage& color, const Intrinsics& intrinsics,
                                const std::vector<const PnpFrameFeatures*>& training,
                                const PnpOptions& options) {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  DetectOrb(color, options, keypoints, descriptors);
  if (keypoints.size() < 4) return std::nullopt;
  std::vector<cv::Point3d> object_points;
  std::vector<cv::Point2d> image_points;
  const cv::BFMatcher matcher(cv::NORM_HAMMING);
  for (const PnpFrameFeatures* frame : training) {
    if (frame->descriptors.rows < 2) continue;
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(descriptors, frame->descriptors, knn, 2);
    for (const std::vector<cv::DMatch>& m : knn) {
      if (m.size() < 2 || m[0].distance >= options.ratio * m[1].distance) continue;
      const Eigen::Vector3d& p = frame->points_world[static_cast<std::size_t>(m[0].trainIdx)];
      object_points.emplace_back(p.x(), p.y(), p.z());
      image_points.emplace_back(keypoints[static_cast<std::size_t>(m[0].queryIdx)].pt);
    }
  }
  if (static_cast<int>(object_points.size()) < options.min_inliers) return std::nullopt;
  const Intrinsics camera = intrinsics.ScaledTo(color.width, color.height);
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const double threshold_px =
      options.reprojection_px * color.width / static_cast<double>(kRio10ImageWidthPx);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  const bool ok = cv::solvePnPRansac(
      object_points, image_points, k, cv::noArray(), rvec, tvec, false, options.ransac_iterations,
      static_cast<float>(threshold_px), 0.999, inliers, cv::SOLVEPNP_AP3P);
  if (!ok || static_cast<int>(inliers.size()) < options.min_inliers) return std::nullopt;
  std::vector<cv::Point3d> in_object;
  std::vector<cv::Point2d> in_image;
  for (const int i : inliers) {
    in_object.push_back(object_points[static_cast<std::size_t>(i)]);
    in_image.push_back(image_points[static_cast<std::size_t>(i)]);
  }
  cv::solvePnPRefineLM(in_object, in_image, k, cv::noArray(), rvec, tvec);
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d cam_from_world_r;
  cv::cv2eigen(r, cam_from_world_r);
  const Eigen::Vector3d cam_from_world_t(tvec.at<double>(0), tvec.at<double>(1),
                                         tvec.at<double>(2));
  if (!cam_from_world_r.allFinite() || !cam_from_world_t.allFinite()) return std::nullopt;
  Pose cam_from_world;
  cam_from_world.rotation = Eigen::Quaterniond(cam_from_world_r).normalized();
  cam_from_world.translation = cam_from_world_t;
  return cam_from_world.Inverse();
}

}  // namespace rio10
