// The per-pixel arithmetic of DCRE along one image row, for one pixel and for 4 (AVX2) or
// 8 (AVX-512) pixels at a time. metrics/dcre.cc and metrics/pose_novelty_rows.cc accumulate
// it differently but share this, so both give bit-identical errors. Internal to metrics/.
// Hand-written intrinsics because the project builds without -march and GCC will not
// auto-vectorise sqrt without -fno-math-errno; the width is chosen at run time from the CPU
// (metrics/base/simd.h). Division and sqrt are IEEE-exact in every width.
#pragma once

#include <immintrin.h>

#include <cmath>
#include <cstdint>

namespace rio10::dcre_kernel {

// One row: the ray in the estimated camera before the depth scale is a * col + b
// (a = R.col(0) / fx, b = R.col(1) (row - cy) / fy + R.col(2) - R.col(0) cx / fx).
struct Row {
  double ax, ay, az;  // per column step
  double bx, by, bz;  // at column 0
  double tx, ty, tz;  // translation of cam_hat_from_cam
  double fx, fy, cx;
  double cy_minus_row;
  double inv_diagonal_px;
  double behind_limit;  // z <= this counts as e = 1: 0 with the option, -inf without
};

// e of one pixel with depth raw != 0 (the caller skips or masks raw == 0).
inline double PixelError(const Row& s, std::uint16_t raw, double col) {
  const double d_m = static_cast<double>(raw) * 0.001;
  const double x = d_m * (s.ax * col + s.bx) + s.tx;
  const double y = d_m * (s.ay * col + s.by) + s.ty;
  const double z = d_m * (s.az * col + s.bz) + s.tz;
  const double inv_z = 1.0 / z;
  const double du = s.fx * x * inv_z + s.cx - col;
  const double dv = s.fy * y * inv_z + s.cy_minus_row;
  const double e_raw = std::sqrt(du * du + dv * dv) * s.inv_diagonal_px;
  // NaN (0/0) compares false and clamps like the official fmin(NaN, 1) = 1.
  double e = e_raw < 1.0 ? e_raw : 1.0;
  if (z <= s.behind_limit) e = 1.0;
  return e;
}

struct RowAvx2 {
  __m256d ax, ay, az, bx, by, bz, tx, ty, tz, fx, fy, cx, cy_minus_row, inv_diagonal, behind_limit,
      one, milli;
};

[[gnu::always_inline]] __attribute__((target("avx2,fma"))) inline RowAvx2 BroadcastAvx2(
    const Row& s) {
  return {_mm256_set1_pd(s.ax),           _mm256_set1_pd(s.ay),
          _mm256_set1_pd(s.az),           _mm256_set1_pd(s.bx),
          _mm256_set1_pd(s.by),           _mm256_set1_pd(s.bz),
          _mm256_set1_pd(s.tx),           _mm256_set1_pd(s.ty),
          _mm256_set1_pd(s.tz),           _mm256_set1_pd(s.fx),
          _mm256_set1_pd(s.fy),           _mm256_set1_pd(s.cx),
          _mm256_set1_pd(s.cy_minus_row), _mm256_set1_pd(s.inv_diagonal_px),
          _mm256_set1_pd(s.behind_limit), _mm256_set1_pd(1.0),
          _mm256_set1_pd(0.001)};
}

// e of 4 pixels (raw depth in mm as doubles, their columns); lanes with raw == 0 hold garbage.
[[gnu::always_inline]] __attribute__((target("avx2,fma"))) inline __m256d PixelErrorsAvx2(
    const RowAvx2& k, __m256d raw, __m256d col) {
  const __m256d d_m = _mm256_mul_pd(raw, k.milli);
  const __m256d x = _mm256_fmadd_pd(d_m, _mm256_fmadd_pd(k.ax, col, k.bx), k.tx);
  const __m256d y = _mm256_fmadd_pd(d_m, _mm256_fmadd_pd(k.ay, col, k.by), k.ty);
  const __m256d z = _mm256_fmadd_pd(d_m, _mm256_fmadd_pd(k.az, col, k.bz), k.tz);
  const __m256d inv_z = _mm256_div_pd(k.one, z);
  const __m256d du = _mm256_fmadd_pd(_mm256_mul_pd(k.fx, x), inv_z, _mm256_sub_pd(k.cx, col));
  const __m256d dv = _mm256_fmadd_pd(_mm256_mul_pd(k.fy, y), inv_z, k.cy_minus_row);
  const __m256d e_raw =
      _mm256_mul_pd(_mm256_sqrt_pd(_mm256_fmadd_pd(du, du, _mm256_mul_pd(dv, dv))), k.inv_diagonal);
  const __m256d e = _mm256_min_pd(e_raw, k.one);  // NaN -> second operand, 1
  return _mm256_blendv_pd(e, k.one, _mm256_cmp_pd(z, k.behind_limit, _CMP_LE_OQ));
}

struct RowAvx512 {
  __m512d ax, ay, az, bx, by, bz, tx, ty, tz, fx, fy, cx, cy_minus_row, inv_diagonal, behind_limit,
      one, milli;
};

[[gnu::always_inline]] __attribute__((target("avx512f"))) inline RowAvx512 BroadcastAvx512(
    const Row& s) {
  return {_mm512_set1_pd(s.ax),           _mm512_set1_pd(s.ay),
          _mm512_set1_pd(s.az),           _mm512_set1_pd(s.bx),
          _mm512_set1_pd(s.by),           _mm512_set1_pd(s.bz),
          _mm512_set1_pd(s.tx),           _mm512_set1_pd(s.ty),
          _mm512_set1_pd(s.tz),           _mm512_set1_pd(s.fx),
          _mm512_set1_pd(s.fy),           _mm512_set1_pd(s.cx),
          _mm512_set1_pd(s.cy_minus_row), _mm512_set1_pd(s.inv_diagonal_px),
          _mm512_set1_pd(s.behind_limit), _mm512_set1_pd(1.0),
          _mm512_set1_pd(0.001)};
}

// e of 8 pixels; lanes with raw == 0 hold garbage.
[[gnu::always_inline]] __attribute__((target("avx512f"))) inline __m512d PixelErrorsAvx512(
    const RowAvx512& k, __m512d raw, __m512d col) {
  const __m512d d_m = _mm512_mul_pd(raw, k.milli);
  const __m512d x = _mm512_fmadd_pd(d_m, _mm512_fmadd_pd(k.ax, col, k.bx), k.tx);
  const __m512d y = _mm512_fmadd_pd(d_m, _mm512_fmadd_pd(k.ay, col, k.by), k.ty);
  const __m512d z = _mm512_fmadd_pd(d_m, _mm512_fmadd_pd(k.az, col, k.bz), k.tz);
  const __m512d inv_z = _mm512_div_pd(k.one, z);
  const __m512d du = _mm512_fmadd_pd(_mm512_mul_pd(k.fx, x), inv_z, _mm512_sub_pd(k.cx, col));
  const __m512d dv = _mm512_fmadd_pd(_mm512_mul_pd(k.fy, y), inv_z, k.cy_minus_row);
  const __m512d e_raw =
      _mm512_mul_pd(_mm512_sqrt_pd(_mm512_fmadd_pd(du, du, _mm512_mul_pd(dv, dv))), k.inv_diagonal);
  const __m512d e = _mm512_min_pd(e_raw, k.one);  // NaN -> second operand, 1
  return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(z, k.behind_limit, _CMP_LE_OQ), e, k.one);
}

}  // namespace rio10::dcre_kernel
