#include "metrics/dcre.h"

#include <immintrin.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "metrics/base/simd.h"
#include "metrics/dcre_row_kernel.h"

namespace rio10 {
namespace {

using dcre_kernel::Row;

std::int64_t SumRowScalar(const Row& s, const std::uint16_t* depth_mm, int begin, int end,
                          double* acc) {
  std::int64_t valid = 0;
  for (int col = begin; col < end; ++col) {
    if (depth_mm[col] == 0) continue;
    acc[col % 8] += dcre_kernel::PixelError(s, depth_mm[col], static_cast<double>(col));
    ++valid;
  }
  return valid;
}

__attribute__((target("avx2,fma"))) std::int64_t SumRowAvx2(const Row& s,
                                                            const std::uint16_t* depth_mm,
                                                            int count, double* acc) {
  const dcre_kernel::RowAvx2 k = dcre_kernel::BroadcastAvx2(s);
  const __m256d zero = _mm256_setzero_pd(), step = _mm256_set1_pd(4.0);
  __m256d col = _mm256_setr_pd(0, 1, 2, 3);
  __m256d sum = _mm256_setzero_pd();
  std::int64_t valid = 0;
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    std::uint64_t packed;
    std::memcpy(&packed, depth_mm + i, sizeof(packed));
    const __m256d raw =
        _mm256_cvtepi32_pd(_mm_cvtepu16_epi32(_mm_cvtsi64_si128(static_cast<long long>(packed))));
    const __m256d e = dcre_kernel::PixelErrorsAvx2(k, raw, col);
    const __m256d is_valid = _mm256_cmp_pd(raw, zero, _CMP_NEQ_OQ);
    sum = _mm256_add_pd(sum, _mm256_and_pd(e, is_valid));
    valid += __builtin_popcount(static_cast<unsigned>(_mm256_movemask_pd(is_valid)));
    col = _mm256_add_pd(col, step);
  }
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, sum);
  for (int lane = 0; lane < 4; ++lane) acc[lane] += lanes[lane];
  return valid + SumRowScalar(s, depth_mm, i, count, acc);
}

// GCC 12 flags its own _mm512_undefined_pd() inside the AVX-512 intrinsics (a known false
// positive): silenced for this one function.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) std::int64_t SumRowAvx512(const Row& s,
                                                             const std::uint16_t* depth_mm,
                                                             int count, double* acc) {
  const dcre_kernel::RowAvx512 k = dcre_kernel::BroadcastAvx512(s);
  const __m512d step = _mm512_set1_pd(8.0);
  __m512d col = _mm512_setr_pd(0, 1, 2, 3, 4, 5, 6, 7);
  __m512d sum = _mm512_setzero_pd();
  std::int64_t valid = 0;
  int i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m128i raw16 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(depth_mm + i));
    const __m512d raw = _mm512_cvtepi32_pd(_mm256_cvtepu16_epi32(raw16));
    const __m512d e = dcre_kernel::PixelErrorsAvx512(k, raw, col);
    const __mmask8 is_valid = _mm512_cmp_pd_mask(raw, _mm512_setzero_pd(), _CMP_NEQ_OQ);
    sum = _mm512_mask_add_pd(sum, is_valid, sum, e);
    valid += __builtin_popcount(static_cast<unsigned>(is_valid));
    col = _mm512_add_pd(col, step);
  }
  alignas(64) double lanes[8];
  _mm512_store_pd(lanes, sum);
  for (int lane = 0; lane < 8; ++lane) acc[lane] += lanes[lane];
  return valid + SumRowScalar(s, depth_mm, i, count, acc);
}

#pragma GCC diagnostic pop

// Adds the e of one row's pixels to acc[8] (independent lanes: a vectorisable reduction
// without fast-math) and returns the number of valid pixels.
std::atomic<int> forced_simd_level{-1};

std::int64_t SumRow(const Row& s, const std::uint16_t* depth_mm, int count, double* acc) {
  switch (SimdWidthCappedAt(forced_simd_level.load(std::memory_order_relaxed))) {
    case SimdWidth::kAvx512:
      return SumRowAvx512(s, depth_mm, count, acc);
    case SimdWidth::kAvx2:
      return SumRowAvx2(s, depth_mm, count, acc);
    case SimdWidth::kScalar:
      break;
  }
  return SumRowScalar(s, depth_mm, 0, count, acc);
}

}  // namespace

namespace dcre_internal {
void LimitSimdForTesting(int level) { forced_simd_level.store(level); }
}  // namespace dcre_internal

Intrinsics IntrinsicsForDepth(const Intrinsics& intrinsics, int width_px, int height_px) {
  if (intrinsics.width_px == width_px && intrinsics.height_px == height_px) return intrinsics;
  return intrinsics.ScaledTo(width_px, height_px);
}

Eigen::Isometry3d CamHatFromCam(const Pose& world_from_cam, const Pose& world_from_cam_hat) {
  // The same pose: exactly the identity (R^T R would be off by rounding).
  if (world_from_cam.rotation.coeffs() == world_from_cam_hat.rotation.coeffs() &&
      world_from_cam.translation == world_from_cam_hat.translation) {
    return Eigen::Isometry3d::Identity();
  }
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
  Row s{};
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
  s.behind_limit =
      options.behind_camera_counts_as_failure ? 0.0 : -std::numeric_limits<double>::infinity();

  DisplacementSum result;
  result.diagonal_px = diagonal_px;
  if (r.isIdentity(0.0) && t.isZero(0.0)) {
    // X' = X: every displacement is exactly 0 (the general arithmetic leaves ~1e-13 px).
    for (const std::uint16_t d : depth_mm.pixels) result.valid_pixels += d != 0;
    return result;
  }
  double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int row = 0; row < depth_mm.height; ++row) {
    const double ry = (row - cy) / fy;
    s.bx = r(0, 1) * ry + r(0, 2) - s.ax * cx;
    s.by = r(1, 1) * ry + r(1, 2) - s.ay * cx;
    s.bz = r(2, 1) * ry + r(2, 2) - s.az * cx;
    s.cy_minus_row = cy - row;
    result.valid_pixels +=
        SumRow(s, depth_mm.pixels.data() + static_cast<std::size_t>(row) * depth_mm.width,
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

Expected<double> MaskedDcre(DepthView depth_mm, ImageView<std::uint8_t> mask,
                            const Intrinsics& intrinsics, const Pose& world_from_cam,
                            const Pose& world_from_cam_hat, const DcreOptions& options) {
  if (auto status = CheckInputs(depth_mm, intrinsics); !status) return status.error();
  if (mask.width != depth_mm.width || mask.height != depth_mm.height ||
      mask.pixels.size() != depth_mm.pixels.size()) {
    return Error{"DCRE: the mask is " + std::to_string(mask.width) + " x " +
                 std::to_string(mask.height) + ", the depth map " + std::to_string(depth_mm.width) +
                 " x " + std::to_string(depth_mm.height)};
  }
  // The pixels outside the mask become invalid (depth 0): the one kernel does the rest.
  DepthImage masked(depth_mm.width, depth_mm.height);
  for (std::size_t i = 0; i < masked.pixels.size(); ++i) {
    masked.pixels[i] = mask.pixels[i] != 0 ? depth_mm.pixels[i] : std::uint16_t{0};
  }
  const Intrinsics k = IntrinsicsForDepth(intrinsics, depth_mm.width, depth_mm.height);
  const DisplacementSum sum = SumClampedPixelDisplacement(
      masked, k, CamHatFromCam(world_from_cam, world_from_cam_hat), options);
  if (sum.valid_pixels == 0) {
    return Error{"DCRE: no pixel of the mask has a valid depth (the mask selects none)"};
  }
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
