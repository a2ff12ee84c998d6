// The DCRE pixel kernel on a band of rows, for the pruned pose novelty search
// (metrics/pose_novelty.h): the same per-pixel arithmetic as SumClampedPixelDisplacement
// (metrics/dcre.h), e = min(||(u - col, v - row)|| / sqrt(W^2 + H^2), 1) summed over the valid
// pixels (D > 0) of rows [row_begin, row_end), so that the search can sum the rows in any order
// and stop as soon as the rows summed plus a lower bound of the others exceed the best.
// Not bit-identical to the whole-image kernel (the additions are grouped differently; the two
// agree to ~1e-13 relative): the search runs the whole-image kernel for a pose that completes.
#pragma once

#include <Eigen/Geometry>

#include "metrics/base/image.h"
#include "metrics/base/simd.h"
#include "metrics/camera.h"
#include "metrics/dcre.h"

namespace rio10 {

class DisplacementRows {
 public:
  // `intrinsics` for the depth map's size (IntrinsicsForDepth), `cam_hat_from_cam` as
  // CamHatFromCam. Keeps references: `depth_mm` must outlive the object.
  DisplacementRows(DepthView depth_mm, const Intrinsics& intrinsics,
                   const Eigen::Isometry3d& cam_hat_from_cam, const DcreOptions& options);

  // Sum of e (normalised, each in [0, 1]) over the valid pixels of rows [row_begin, row_end).
  double SumNormalized(int row_begin, int row_end) const;

 private:
  DepthView depth_mm_;
  double r_[3][3];
  double t_[3];
  double fx_, fy_, cx_, cy_;
  double inv_diagonal_px_;
  bool behind_counts_as_failure_;
};

namespace pose_novelty_internal {
// Tests only: cap the SIMD width of the row kernel and the bounds (0 scalar, 1 AVX2,
// 2 AVX-512, -1 = detect).
void LimitSimdForTesting(int level);
// The width in use: the CPU's, capped by LimitSimdForTesting.
SimdWidth ActiveSimdWidth();
}  // namespace pose_novelty_internal

}  // namespace rio10
