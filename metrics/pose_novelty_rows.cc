#include "metrics/pose_novelty_rows.h"

#include "metrics/dcre_row_kernel.h"

#include <immintrin.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace rio10 {
namespace {

using dcre_kernel::Row;

double SumRowScalar(const Row& s, const std::uint16_t* depth_mm, int begin, int end) {
  double sum = 0;
  for (int i = begin; i < end; ++i) {
    if (depth_mm[i] != 0) sum += dcre_kernel::PixelError(s, depth_mm[i], static_cast<double>(i));
  }
  return sum;
}

__attribute__((target("avx2,fma"))) double SumRowAvx2(const Row& s, const std::uint16_t* depth_mm,
                                                      int count) {
  const dcre_kernel::RowAvx2 k = dcre_kernel::BroadcastAvx2(s);
  const __m256d zero = _mm256_setzero_pd(), step = _mm256_set1_pd(4.0);
  __m256d col = _mm256_setr_pd(0, 1, 2, 3);
  __m256d sum = _mm256_setzero_pd();
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    std::uint64_t packed;
    std::memcpy(&packed, depth_mm + i, sizeof(packed));
    if (packed == 0) {  // no valid pixel among the four (common at the image borders)
      col = _mm256_add_pd(col, step);
      continue;
    }
    const __m256d raw =
        _mm256_cvtepi32_pd(_mm_cvtepu16_epi32(_mm_cvtsi64_si128(static_cast<long long>(packed))));
    const __m256d e = dcre_kernel::PixelErrorsAvx2(k, raw, col);
    sum = _mm256_add_pd(sum, _mm256_and_pd(e, _mm256_cmp_pd(raw, zero, _CMP_NEQ_OQ)));
    col = _mm256_add_pd(col, step);
  }
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, sum);
  return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + SumRowScalar(s, depth_mm, i, count);
}

// GCC 12 flags its own _mm512_undefined_pd() inside the AVX-512 intrinsics (a known false
// positive, as in metrics/dcre.cc): silenced for this one function.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) double SumRowAvx512(const Row& s, const std::uint16_t* depth_mm,
                                                       int count) {
  const dcre_kernel::RowAvx512 k = dcre_kernel::BroadcastAvx512(s);
  const __m512d step = _mm512_set1_pd(8.0);
  __m512d col = _mm512_setr_pd(0, 1, 2, 3, 4, 5, 6, 7);
  __m512d sum = _mm512_setzero_pd();
  int i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m128i raw16 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(depth_mm + i));
    if (_mm_testz_si128(raw16, raw16)) {  // no valid pixel among the eight
      col = _mm512_add_pd(col, step);
      continue;
    }
    const __m512d raw = _mm512_cvtepi32_pd(_mm256_cvtepu16_epi32(raw16));
    const __m512d e = dcre_kernel::PixelErrorsAvx512(k, raw, col);
    const __mmask8 is_valid = _mm512_cmp_pd_mask(raw, _mm512_setzero_pd(), _CMP_NEQ_OQ);
    sum = _mm512_mask_add_pd(sum, is_valid, sum, e);
    col = _mm512_add_pd(col, step);
  }
  alignas(64) double lanes[8];
  _mm512_store_pd(lanes, sum);
  return ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) +
         ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7])) + SumRowScalar(s, depth_mm, i, count);
}
#pragma GCC diagnostic pop

std::atomic<int> forced_simd_level{-1};

}  // namespace

namespace pose_novelty_internal {
void LimitSimdForTesting(int level) { forced_simd_level.store(level); }
SimdWidth ActiveSimdWidth() {
  return SimdWidthCappedAt(forced_simd_level.load(std::memory_order_relaxed));
}
}  // namespace pose_novelty_internal

DisplacementRows::DisplacementRows(DepthView depth_mm, const Intrinsics& intrinsics,
                                   const Eigen::Isometry3d& cam_hat_from_cam,
                                   const DcreOptions& options)
    : depth_mm_(depth_mm),
      fx_(intrinsics.fx),
      fy_(intrinsics.fy),
      cx_(intrinsics.cx),
      cy_(intrinsics.cy),
      behind_counts_as_failure_(options.behind_camera_counts_as_failure) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r_[i][j] = cam_hat_from_cam.linear()(i, j);
    t_[i] = cam_hat_from_cam.translation()(i);
  }
  inv_diagonal_px_ = 1.0 / std::sqrt(static_cast<double>(depth_mm.width) * depth_mm.width +
                                     static_cast<double>(depth_mm.height) * depth_mm.height);
}

double DisplacementRows::SumNormalized(int row_begin, int row_end) const {
  Row s{};
  s.ax = r_[0][0] / fx_;
  s.ay = r_[1][0] / fx_;
  s.az = r_[2][0] / fx_;
  s.tx = t_[0];
  s.ty = t_[1];
  s.tz = t_[2];
  s.fx = fx_;
  s.fy = fy_;
  s.cx = cx_;
  s.inv_diagonal_px = inv_diagonal_px_;
  s.behind_limit = behind_counts_as_failure_ ? 0.0 : -std::numeric_limits<double>::infinity();
  const SimdWidth level = pose_novelty_internal::ActiveSimdWidth();
  double sum = 0;
  for (int row = row_begin; row < row_end; ++row) {
    const double ry = (row - cy_) / fy_;
    s.bx = r_[0][1] * ry + r_[0][2] - s.ax * cx_;
    s.by = r_[1][1] * ry + r_[1][2] - s.ay * cx_;
    s.bz = r_[2][1] * ry + r_[2][2] - s.az * cx_;
    s.cy_minus_row = cy_ - row;
    const std::uint16_t* pixels =
        depth_mm_.pixels.data() + static_cast<std::size_t>(row) * depth_mm_.width;
    switch (level) {
      case SimdWidth::kAvx512:
        sum += SumRowAvx512(s, pixels, depth_mm_.width);
        break;
      case SimdWidth::kAvx2:
        sum += SumRowAvx2(s, pixels, depth_mm_.width);
        break;
      case SimdWidth::kScalar:
        sum += SumRowScalar(s, pixels, 0, depth_mm_.width);
        break;
    }
  }
  return sum;
}

}  // namespace rio10
