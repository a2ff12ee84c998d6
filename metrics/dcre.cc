#include "metrics/dcre.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace rio10 {
namespace {

// Geometry of one row, shared by the pixels of that row: the ray direction in the estimated
// camera before the depth scale is a * col + b (a = R.col(0) / fx,
// b = R.col(1) (row - cy) / fy + R.col(2) - R.col(0) cx / fx).
struct RowSetup {
  double ax, ay, az;  // per column step
  double bx, by, bz;  // at column 0
  double tx, ty, tz;  // translation of cam_hat_from_cam
  double fx, fy, cx;
  double cy_minus_row;
  double inv_diagonal_px;
  bool behind_counts_as_failure;
};

// Pixels [col0, col0 + count) of one row: adds the clamped normalised displacements e to acc[8]
// (eight independent lanes so the compiler can vectorise the reduction without fast-math) and
// returns the number of valid pixels. Cloned for AVX-512/AVX2 with a runtime choice; math-errno
// is off here so that sqrt vectorises (its argument is a sum of squares, never negative).
__attribute__((target_clones("avx512f", "avx2", "default"), optimize("no-math-errno"))) std::int64_t
SumRowSpan(const RowSetup& s, const std::uint16_t* depth_mm, int col0, int count, double* acc) {
  constexpr int kChunk = 128;
  alignas(64) double e[kChunk];
  std::int64_t valid = 0;
  for (int start = 0; start < count; start += kChunk) {
    const int n = std::min(kChunk, count - start);
    const std::uint16_t* p = depth_mm + start;
    for (int i = 0; i < n; ++i) {
      const double col = static_cast<double>(col0 + start + i);
      const double d_m = static_cast<double>(p[i]) * 0.001;
      const double x = d_m * (s.ax * col + s.bx) + s.tx;
      const double y = d_m * (s.ay * col + s.by) + s.ty;
      const double z = d_m * (s.az * col + s.bz) + s.tz;
      const double inv_z = 1.0 / z;
      const double du = s.fx * x * inv_z + s.cx - col;
      const double dv = s.fy * y * inv_z + s.cy_minus_row;
      const double e_raw = std::sqrt(du * du + dv * dv) * s.inv_diagonal_px;
      // NaN (0/0) compares false and clamps like the official fmin(NaN, 1) = 1.
      double clamped = e_raw < 1.0 ? e_raw : 1.0;
      if (s.behind_counts_as_failure) clamped = z > 0 ? clamped : 1.0;
      e[i] = p[i] != 0 ? clamped : 0.0;
      valid += p[i] != 0 ? 1 : 0;
    }
    int i = 0;
    for (; i + 8 <= n; i += 8) {
      for (int lane = 0; lane < 8; ++lane) acc[lane] += e[i + lane];
    }
    for (; i < n; ++i) acc[i % 8] += e[i];
  }
  return valid;
}

}  // namespace

Intrinsics IntrinsicsForDepth(const Intrinsics& intrinsics, int width_px, int height_px) {
  if (intrinsics.width_px == width_px && intrinsics.height_px == height_px) return intrinsics;
  return intrinsics.ScaledTo(width_px, height_px);
}

Eigen::Isometry3d CamHatFromCam(const Pose& world_from_cam, const Pose& world_from_cam_hat) {
  const Eigen::Matrix3d world_from_cam_hat_rot =
      world_from_cam_hat.rotation.normalized().toRotationMatrix();
  Eigen::Isometry3d cam_hat_from_cam = Eigen::Isometry3d::Identity();
  cam_hat_from_cam.linear() =
      world_from_cam_hat_rot.transpose() * world_from_cam.rotation.normalized().toRotationMatrix();
  cam_hat_from_cam.translation() = world_from_cam_hat_rot.transpose() *
                                   (world_from_cam.translation - world_from_cam_hat.translation);
  return cam_hat_from_cam;
}

DisplacementSum SumClampedPixelDisplacement(DepthView depth_mm, const Intrinsics& intrinsics,
                                            const Eigen::Isometry3d& cam_hat_from_cam,
                                            const DcreOptions& options, double stop_above_px) {
  const Eigen::Matrix3d& r = cam_hat_from_cam.linear();
  const Eigen::Vector3d& t = cam_hat_from_cam.translation();
  const double fx = intrinsics.fx, fy = intrinsics.fy, cx = intrinsics.cx, cy = intrinsics.cy;
  RowSetup s{};
  s.ax = r(0, 0) / fx;
  s.ay = r(1, 0) / fx;
  s.az = r(2, 0) / fx;
  s.tx = t.x();
  s.ty = t.y();
  s.tz = t.z();
  s.fx = fx;
  s.fy = fy;
  s.cx = cx;
  const double diagonal_px = std::sqrt(static_cast<double>(depth_mm.width) * depth_mm.width +
                                       static_cast<double>(depth_mm.height) * depth_mm.height);
  s.inv_diagonal_px = 1.0 / diagonal_px;
  const double stop_above = stop_above_px / diagonal_px;
  s.behind_counts_as_failure = options.behind_camera_counts_as_failure;

  DisplacementSum result;
  result.diagonal_px = diagonal_px;
  double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int row = 0; row < depth_mm.height; ++row) {
    const double ry = (row - cy) / fy;
    s.bx = r(0, 1) * ry + r(0, 2) - s.ax * cx;
    s.by = r(1, 1) * ry + r(1, 2) - s.ay * cx;
    s.bz = r(2, 1) * ry + r(2, 2) - s.az * cx;
    s.cy_minus_row = cy - row;
    result.valid_pixels +=
        SumRowSpan(s, depth_mm.pixels.data() + static_cast<std::size_t>(row) * depth_mm.width, 0,
                   depth_mm.width, acc);
    if (stop_above < std::numeric_limits<double>::infinity()) {
      const double partial =
          ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
      if (partial > stop_above) {
        result.sum_normalized = partial;
        result.stopped_early = row + 1 < depth_mm.height;
        return result;
      }
    }
  }
  result.sum_normalized =
      ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  return result;
}

namespace {

Status CheckInputs(DepthView depth_mm, const Intrinsics& intrinsics) {
  if (depth_mm.width <= 0 || depth_mm.height <= 0 ||
      depth_mm.pixels.size() !=
          static_cast<std::size_t>(depth_mm.width) * static_cast<std::size_t>(depth_mm.height)) {
    return Error{"DCRE: depth map is empty or its size does not match its pixel count"};
  }
  if (!(intrinsics.fx > 0) || !(intrinsics.fy > 0) || intrinsics.width_px <= 0) {
    return Error{"DCRE: degenerate intrinsics (fx = " + std::to_string(intrinsics.fx) +
                 ", fy = " + std::to_string(intrinsics.fy) + ")"};
  }
  return OkStatus();
}

const char kNoValidPixel[] =
    "DCRE: the depth map has no valid pixel (every depth is 0): a data error, not a score";

}  // namespace

Expected<double> Dcre(DepthView depth_mm, const Intrinsics& intrinsics, const Pose& world_from_cam,
                      const Pose& world_from_cam_hat, const DcreOptions& options) {
  if (auto status = CheckInputs(depth_mm, intrinsics); !status) return status.error();
  const Intrinsics k = IntrinsicsForDepth(intrinsics, depth_mm.width, depth_mm.height);
  const DisplacementSum sum = SumClampedPixelDisplacement(
      depth_mm, k, CamHatFromCam(world_from_cam, world_from_cam_hat), options);
  if (sum.valid_pixels == 0) return Error{kNoValidPixel};
  return sum.sum_normalized / static_cast<double>(sum.valid_pixels);
}

Expected<double> DcreStraightforward(DepthView depth_mm, const Intrinsics& intrinsics,
                                     const Pose& world_from_cam, const Pose& world_from_cam_hat,
                                     const DcreOptions& options) {
  if (auto status = CheckInputs(depth_mm, intrinsics); !status) return status.error();
  const Intrinsics k = IntrinsicsForDepth(intrinsics, depth_mm.width, depth_mm.height);
  const Eigen::Matrix4d cam_hat_from_cam =
      world_from_cam_hat.Matrix().inverse() * world_from_cam.Matrix();
  const double diagonal_px = std::sqrt(static_cast<double>(depth_mm.width) * depth_mm.width +
                                       static_cast<double>(depth_mm.height) * depth_mm.height);
  double sum = 0;
  std::int64_t valid = 0;
  for (int row = 0; row < depth_mm.height; ++row) {
    for (int col = 0; col < depth_mm.width; ++col) {
      const std::uint16_t depth = depth_mm.at(col, row);
      if (depth == 0) continue;
      const double d_m = depth / 1000.0;
      const Eigen::Vector4d point_in_cam(d_m * (col - k.cx) / k.fx, d_m * (row - k.cy) / k.fy, d_m,
                                         1.0);
      const Eigen::Vector4d point_in_cam_hat = cam_hat_from_cam * point_in_cam;
      const double u = k.fx * point_in_cam_hat.x() / point_in_cam_hat.z() + k.cx;
      const double v = k.fy * point_in_cam_hat.y() / point_in_cam_hat.z() + k.cy;
      double e = std::fmin(std::hypot(u - col, v - row) / diagonal_px, 1.0);
      if (options.behind_camera_counts_as_failure && !(point_in_cam_hat.z() > 0)) e = 1.0;
      sum += e;
      ++valid;
    }
  }
  if (valid == 0) return Error{kNoValidPixel};
  return sum / static_cast<double>(valid);
}

}  // namespace rio10
