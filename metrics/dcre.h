// Dense Correspondence Re-projection Error (docs/METRICS.md, thesis Sec. 8.2).
//
// For every pixel (col, row) of the ground-truth frame's rendered depth map D (W x H, mm) with
// D > 0: d = D / 1000, X = (d (col - cx) / fx, d (row - cy) / fy, d) in the true camera,
// X' = inv(P^) P X in the estimated camera, (u, v) = (fx X'x / X'z + cx, fy X'y / X'z + cy),
// e = min(||(u - col, v - row)|| / sqrt(W^2 + H^2), 1). DCRE = mean of e over those pixels.
// Integer pixel coordinates (no +0.5), as the official evaluator. Double precision throughout
// (the official one uses float; the two agree to about 1e-5).
#pragma once

#include <cstdint>
#include <limits>

#include <Eigen/Geometry>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"
#include "metrics/camera.h"

namespace rio10 {

struct DcreOptions {
  // Points that land on or behind the estimated camera (X'z <= 0) follow the same arithmetic
  // by default (official behaviour: usually a huge displacement, clamped to 1); with this set
  // they count as e = 1 whatever their projection.
  bool behind_camera_counts_as_failure = false;
};

// Intrinsics for a depth map of width_px: `intrinsics` unchanged when its width matches,
// otherwise scaled by width_px / intrinsics.width_px (docs/FORMATS.md#dataset-layout, as the
// official one).
Intrinsics IntrinsicsForDepth(const Intrinsics& intrinsics, int width_px, int height_px);

// The relative transform of DCRE: maps points in the true camera to the estimated camera,
// cam_hat_from_cam = inv(world_from_cam_hat) * world_from_cam.
Eigen::Isometry3d CamHatFromCam(const Pose& world_from_cam, const Pose& world_from_cam_hat);

// Sum over valid pixels (D > 0) of e = min(||(u - col, v - row)|| / diagonal, 1), diagonal =
// sqrt(W^2 + H^2): the kernel under DCRE (= sum_normalized / valid_pixels) and pose novelty
// (docs/METRICS.md: DCRE * diagonal = sum_px() / valid_pixels, in pixels). `intrinsics` must be for
// the depth map's size (see IntrinsicsForDepth). Stops early, after a row, once sum_px()
// exceeds stop_above_px (for pruned minimum searches; `stopped_early` then says the sum is
// partial and already > the bound). No allocation; thread-safe; about 1 ns per pixel.
struct DisplacementSum {
  double sum_normalized = 0;  // sum of e over the pixels visited
  std::int64_t valid_pixels = 0;
  double diagonal_px = 0;
  bool stopped_early = false;
  double sum_px() const { return sum_normalized * diagonal_px; }
};
DisplacementSum SumClampedPixelDisplacement(
    DepthView depth_mm, const Intrinsics& intrinsics, const Eigen::Isometry3d& cam_hat_from_cam,
    const DcreOptions& options = {},
    double stop_above_px = std::numeric_limits<double>::infinity());

// DCRE in [0, 1] of an estimated pose against the true pose. `intrinsics` are the sequence's
// (any image size; scaled to the depth map with IntrinsicsForDepth). Error when the depth map
// has no valid pixel (a data error, never a score) or the intrinsics are degenerate.
Expected<double> Dcre(DepthView depth_mm, const Intrinsics& intrinsics, const Pose& world_from_cam,
                      const Pose& world_from_cam_hat, const DcreOptions& options = {});

// DCRE over part of the image: the mean of the same per-pixel e over the pixels with
// mask != 0 and D > 0 only (`mask` has the depth map's size), e.g. one object's pixels
// (docs/METRICS.md, "Object-aligned failures"). Errors as Dcre, and when no pixel is both
// valid and in the mask, or the mask's size differs.
Expected<double> MaskedDcre(DepthView depth_mm, ImageView<std::uint8_t> mask,
                            const Intrinsics& intrinsics, const Pose& world_from_cam,
                            const Pose& world_from_cam_hat, const DcreOptions& options = {});

// The straightforward formula, pixel by pixel with a 4x4 homogeneous matrix product each:
// slow, the reference the fast kernel is tested and benchmarked against.
Expected<double> DcreStraightforward(DepthView depth_mm, const Intrinsics& intrinsics,
                                     const Pose& world_from_cam, const Pose& world_from_cam_hat,
                                     const DcreOptions& options = {});

namespace dcre_internal {
// Tests only: cap the SIMD width of the kernel (0 scalar, 1 AVX2, 2 AVX-512, -1 = detect).
void LimitSimdForTesting(int level);
}  // namespace dcre_internal

}  // namespace rio10
