#include "metrics/pose_novelty_bound.h"

#include <immintrin.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "metrics/pose_novelty_rows.h"

namespace rio10 {
namespace {

constexpr std::size_t kLanes = 8;  // padding of the tile arrays (the AVX-512 width)

// The box of one tile while its pixels are read.
struct TileBox {
  int col_lo = 0, col_hi = 0, row_lo = 0, row_hi = 0;
  std::uint16_t d_lo = 0, d_hi = 0;  // raw depth, mm
  int count = 0;
};

void Merge(TileBox& into, const TileBox& box) {
  if (box.count == 0) return;
  if (into.count == 0) {
    into = box;
    return;
  }
  into.col_lo = std::min(into.col_lo, box.col_lo);
  into.col_hi = std::max(into.col_hi, box.col_hi);
  into.row_lo = std::min(into.row_lo, box.row_lo);
  into.row_hi = std::max(into.row_hi, box.row_hi);
  into.d_lo = std::min(into.d_lo, box.d_lo);
  into.d_hi = std::max(into.d_hi, box.d_hi);
  into.count += box.count;
}

// The valid pixels of pixels[begin, end) in one row.
TileBox ScanChunk(const std::uint16_t* pixels, int begin, int end, int row) {
  TileBox part{end, -1, row, row, 0xFFFF, 0, 0};
  for (int col = begin; col < end; ++col) {
    const std::uint16_t raw = pixels[col];
    if (raw == 0) continue;
    part.col_lo = std::min(part.col_lo, col);
    part.col_hi = col;
    part.d_lo = std::min(part.d_lo, raw);
    part.d_hi = std::max(part.d_hi, raw);
    ++part.count;
  }
  return part;
}

// The same for eight pixels at once: min and max depth by _mm_minpos_epu16 (the zeros moved
// out of the way), first, last and count from the mask of valid pixels.
__attribute__((target("sse4.1"))) TileBox ScanEightSse41(const std::uint16_t* pixels, int begin,
                                                         int row) {
  const __m128i raw = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pixels + begin));
  const __m128i is_zero = _mm_cmpeq_epi16(raw, _mm_setzero_si128());
  const unsigned valid = ~static_cast<unsigned>(_mm_movemask_epi8(is_zero)) & 0xFFFFu;
  TileBox part{};
  if (valid == 0) return part;
  // Zeros become 0xFFFF for the minimum; for the maximum, the minimum of ~raw (zeros give
  // 0xFFFF, above every valid pixel's ~raw).
  part.d_lo = static_cast<std::uint16_t>(
      _mm_extract_epi16(_mm_minpos_epu16(_mm_or_si128(raw, is_zero)), 0));
  part.d_hi = static_cast<std::uint16_t>(
      0xFFFF - _mm_extract_epi16(_mm_minpos_epu16(_mm_xor_si128(raw, _mm_set1_epi16(-1))), 0));
  part.col_lo = begin + __builtin_ctz(valid) / 2;
  part.col_hi = begin + (31 - __builtin_clz(valid)) / 2;
  part.row_lo = part.row_hi = row;
  part.count = __builtin_popcount(valid) / 2;
  return part;
}

// A whole 8 x 8 tile (`rows` <= 8 rows from row0, 8 columns from col) at once: per-lane min
// and max over its rows, the rows' masks ORed (first and last column) and counted; the same box
// as merging ScanEightSse41 row by row (minima, maxima and counts are order-free).
__attribute__((target("sse4.1,popcnt"))) TileBox ScanTileSse41(const std::uint16_t* pixels,
                                                               std::size_t stride, int col,
                                                               int row0, int rows) {
  const __m128i zero = _mm_setzero_si128();
  __m128i lo = _mm_set1_epi16(-1), hi = zero;
  unsigned any = 0, rows_valid = 0;  // columns (2 bits each) and rows with a valid pixel
  int count2 = 0;                    // twice the count
  for (int r = 0; r < rows; ++r) {   // branch-free: holes are common and irregular
    const __m128i raw = _mm_loadu_si128(reinterpret_cast<const __m128i*>(
        pixels + static_cast<std::size_t>(row0 + r) * stride + col));
    const __m128i is_zero = _mm_cmpeq_epi16(raw, zero);
    const unsigned valid = ~static_cast<unsigned>(_mm_movemask_epi8(is_zero)) & 0xFFFFu;
    any |= valid;
    rows_valid |= static_cast<unsigned>(valid != 0) << r;
    count2 += __builtin_popcount(valid);
    lo = _mm_min_epu16(lo, _mm_or_si128(raw, is_zero));  // zeros as 0xFFFF
    hi = _mm_max_epu16(hi, raw);
  }
  TileBox box{};
  if (count2 == 0) return box;
  box.d_lo = static_cast<std::uint16_t>(_mm_extract_epi16(_mm_minpos_epu16(lo), 0));
  box.d_hi = static_cast<std::uint16_t>(
      0xFFFF - _mm_extract_epi16(_mm_minpos_epu16(_mm_xor_si128(hi, _mm_set1_epi16(-1))), 0));
  box.col_lo = col + __builtin_ctz(any) / 2;
  box.col_hi = col + (31 - __builtin_clz(any)) / 2;
  box.row_lo = row0 + __builtin_ctz(rows_valid);
  box.row_hi = row0 + (31 - __builtin_clz(rows_valid));
  box.count = count2 / 2;
  return box;
}

// The whole tiles of one band (`rows` <= 8 rows from row0), two neighbours (16 columns) per
// AVX2 vector, the rows read in order (the depth map streams from memory): per lane the
// minimum, maximum, valid count (at most 8) and a bit per row with a valid pixel, then per
// tile the lanes reduced. The same boxes as ScanTileSse41 on each tile.
constexpr std::size_t kPairLanes = 4 * 16;  // lo, hi, count, row bits: 16 lanes each

__attribute__((target("avx2,popcnt"))) void ScanBandPairsAvx2(const std::uint16_t* pixels,
                                                              std::size_t stride, int pairs,
                                                              int row0, int rows,
                                                              std::vector<std::uint16_t>& lanes,
                                                              TileBox* out) {
  const __m256i zero = _mm256_setzero_si256(), one = _mm256_set1_epi16(1);
  lanes.assign(static_cast<std::size_t>(pairs) * kPairLanes, 0);
  const auto at = [&lanes](int p, int which) {
    return reinterpret_cast<__m256i*>(lanes.data() + static_cast<std::size_t>(p) * kPairLanes +
                                      16 * which);
  };
  for (int p = 0; p < pairs; ++p) _mm256_storeu_si256(at(p, 0), _mm256_set1_epi16(-1));
  for (int r = 0; r < rows; ++r) {
    const std::uint16_t* row = pixels + static_cast<std::size_t>(row0 + r) * stride;
    const __m128i shift = _mm_cvtsi32_si128(r);
    for (int p = 0; p < pairs; ++p) {
      const __m256i raw = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 16 * p));
      const __m256i is_zero = _mm256_cmpeq_epi16(raw, zero);
      const __m256i valid_one = _mm256_andnot_si256(is_zero, one);
      // zeros as 0xFFFF for the minimum
      _mm256_storeu_si256(
          at(p, 0), _mm256_min_epu16(_mm256_loadu_si256(at(p, 0)), _mm256_or_si256(raw, is_zero)));
      _mm256_storeu_si256(at(p, 1), _mm256_max_epu16(_mm256_loadu_si256(at(p, 1)), raw));
      _mm256_storeu_si256(at(p, 2), _mm256_add_epi16(_mm256_loadu_si256(at(p, 2)), valid_one));
      _mm256_storeu_si256(at(p, 3), _mm256_or_si256(_mm256_loadu_si256(at(p, 3)),
                                                    _mm256_sll_epi16(valid_one, shift)));
    }
  }
  for (int p = 0; p < pairs; ++p) {
    const __m256i l_lo = _mm256_loadu_si256(at(p, 0)), l_hi = _mm256_loadu_si256(at(p, 1));
    const __m256i l_count = _mm256_loadu_si256(at(p, 2)), l_rows = _mm256_loadu_si256(at(p, 3));
    for (int t = 0; t < 2; ++t) {
      const auto half = [t](__m256i v) __attribute__((target("avx2"))) {
        return t ? _mm256_extracti128_si256(v, 1) : _mm256_castsi256_si128(v);
      };
      const __m128i n = half(l_count);
      const __m128i sums = _mm_sad_epu8(n, _mm_setzero_si128());  // counts fit their low bytes
      const int tile_count = _mm_cvtsi128_si32(sums) + _mm_extract_epi16(sums, 4);
      TileBox box{};
      if (tile_count > 0) {
        const int tile_col = 16 * p + 8 * t;
        box.d_lo = static_cast<std::uint16_t>(_mm_extract_epi16(_mm_minpos_epu16(half(l_lo)), 0));
        box.d_hi = static_cast<std::uint16_t>(
            0xFFFF -
            _mm_extract_epi16(_mm_minpos_epu16(_mm_xor_si128(half(l_hi), _mm_set1_epi16(-1))), 0));
        const unsigned cols =
            static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpgt_epi16(n, _mm_setzero_si128())));
        box.col_lo = tile_col + __builtin_ctz(cols) / 2;
        box.col_hi = tile_col + (31 - __builtin_clz(cols)) / 2;
        __m128i bits = half(l_rows);
        bits = _mm_or_si128(bits, _mm_srli_si128(bits, 8));
        bits = _mm_or_si128(bits, _mm_srli_si128(bits, 4));
        bits = _mm_or_si128(bits, _mm_srli_si128(bits, 2));
        const unsigned rows_valid = static_cast<unsigned>(_mm_extract_epi16(bits, 0));
        box.row_lo = row0 + __builtin_ctz(rows_valid);
        box.row_hi = row0 + (31 - __builtin_clz(rows_valid));
        box.count = tile_count;
      }
      out[2 * p + t] = box;
    }
  }
}

void Append(const TileBox& box, NoveltyTiles* tiles) {
  // w as the kernel sees it, 1 / (raw * 0.001); the half width is widened by a relative 1e-12
  // against the rounding of these divisions.
  const double w_lo = 1.0 / (box.d_hi * 0.001), w_hi = 1.0 / (box.d_lo * 0.001);
  tiles->col_mid.push_back(0.5 * (box.col_lo + box.col_hi));
  tiles->row_mid.push_back(0.5 * (box.row_lo + box.row_hi));
  tiles->w_mid.push_back(0.5 * (w_lo + w_hi));
  tiles->col_half.push_back(0.5 * (box.col_hi - box.col_lo));
  tiles->row_half.push_back(0.5 * (box.row_hi - box.row_lo));
  tiles->w_half.push_back(0.5 * (w_hi - w_lo) + 1e-12 * w_hi);
  tiles->count.push_back(box.count);
}

void Reserve(std::size_t size, NoveltyTiles* tiles) {
  for (std::vector<double>* v : {&tiles->col_mid, &tiles->row_mid, &tiles->w_mid, &tiles->col_half,
                                 &tiles->row_half, &tiles->w_half, &tiles->count}) {
    v->reserve(size);
  }
}

// Empty tiles up to a multiple of kLanes: count 0 contributes 0 whatever the rest gives (the
// clamp turns a NaN into 1 before the product).
void Pad(NoveltyTiles* tiles) {
  while (tiles->size() % kLanes != 0) {
    tiles->col_mid.push_back(0);
    tiles->row_mid.push_back(0);
    tiles->w_mid.push_back(1);
    tiles->col_half.push_back(0);
    tiles->row_half.push_back(0);
    tiles->w_half.push_back(0);
    tiles->count.push_back(0);
  }
}

// Per tile: the scalar arithmetic the SIMD versions repeat (see the header for the derivation).
NoveltyBound BoundScalar(const NoveltyTiles& tiles, std::size_t begin, std::size_t end,
                         const NoveltyBoundSetup& s) {
  NoveltyBound out;
  for (std::size_t i = begin; i < end; ++i) {
    const double c0 = tiles.col_mid[i], r0 = tiles.row_mid[i], w0 = tiles.w_mid[i];
    const double hc = tiles.col_half[i], hr = tiles.row_half[i], hw = tiles.w_half[i];
    const double a0 = s.a_col * c0 + s.a_row * r0 + s.a_w * w0 + s.a_1;
    const double cc0 = s.c_col * c0 + s.c_row * r0 + s.c_w * w0 + s.c_1;
    const double b0 = s.b_col * c0 + s.b_row * r0 + s.b_w * w0 + s.b_1;
    const double b_half = std::fabs(s.b_col) * hc + std::fabs(s.b_row) * hr + std::fabs(s.b_w) * hw;
    const double cx_c = s.cx - c0, cy_r = s.cy - r0;
    const double nu0 = s.fx * a0 + cx_c * b0;
    const double nv0 = s.fy * cc0 + cy_r * b0;
    const double abs_b0 = std::fabs(b0);
    const double tolerance = 1e-10 * (s.fx * std::fabs(a0) + s.fy * std::fabs(cc0) +
                                      (std::fabs(cx_c) + std::fabs(cy_r) + 1) * abs_b0);
    const double nu_half = std::fabs(s.fx * s.a_col + cx_c * s.b_col - b0) * hc +
                           std::fabs(s.fx * s.a_row + cx_c * s.b_row) * hr +
                           std::fabs(s.fx * s.a_w + cx_c * s.b_w) * hw + hc * b_half + tolerance;
    const double nv_half = std::fabs(s.fy * s.c_col + cy_r * s.b_col) * hc +
                           std::fabs(s.fy * s.c_row + cy_r * s.b_row - b0) * hr +
                           std::fabs(s.fy * s.c_w + cy_r * s.b_w) * hw + hr * b_half + tolerance;
    const double count = tiles.count[i];
    const double e_centre = std::sqrt(nu0 * nu0 + nv0 * nv0) / abs_b0 * s.inv_diagonal;
    out.estimate += count * (e_centre < 1.0 ? e_centre : 1.0);  // NaN -> 1
    if (!(abs_b0 > b_half)) continue;  // B (the points' z) may change sign: no bound
    const double gap_u = std::fabs(nu0) - nu_half > 0 ? std::fabs(nu0) - nu_half : 0.0;
    const double gap_v = std::fabs(nv0) - nv_half > 0 ? std::fabs(nv0) - nv_half : 0.0;
    const double e = std::sqrt(gap_u * gap_u + gap_v * gap_v) / (abs_b0 + b_half) * s.inv_diagonal;
    out.lower_bound += count * (e < 1.0 ? e : 1.0);
  }
  return out;
}

// GCC 12 flags its own _mm512_undefined_pd() inside the AVX-512 intrinsics (a known false
// positive, as in metrics/dcre.cc): silenced for this one function.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) NoveltyBound BoundAvx512(const NoveltyTiles& tiles,
                                                            std::size_t begin, std::size_t end,
                                                            const NoveltyBoundSetup& s) {
  const __m512d a_col = _mm512_set1_pd(s.a_col), a_row = _mm512_set1_pd(s.a_row);
  const __m512d a_w = _mm512_set1_pd(s.a_w), a_1 = _mm512_set1_pd(s.a_1);
  const __m512d c_col = _mm512_set1_pd(s.c_col), c_row = _mm512_set1_pd(s.c_row);
  const __m512d c_w = _mm512_set1_pd(s.c_w), c_1 = _mm512_set1_pd(s.c_1);
  const __m512d b_col = _mm512_set1_pd(s.b_col), b_row = _mm512_set1_pd(s.b_row);
  const __m512d b_w = _mm512_set1_pd(s.b_w), b_1 = _mm512_set1_pd(s.b_1);
  const __m512d abs_b_col = _mm512_set1_pd(std::fabs(s.b_col));
  const __m512d abs_b_row = _mm512_set1_pd(std::fabs(s.b_row));
  const __m512d abs_b_w = _mm512_set1_pd(std::fabs(s.b_w));
  const __m512d fx = _mm512_set1_pd(s.fx), fy = _mm512_set1_pd(s.fy);
  const __m512d cx = _mm512_set1_pd(s.cx), cy = _mm512_set1_pd(s.cy);
  const __m512d fx_a_col = _mm512_set1_pd(s.fx * s.a_col),
                fx_a_row = _mm512_set1_pd(s.fx * s.a_row);
  const __m512d fx_a_w = _mm512_set1_pd(s.fx * s.a_w);
  const __m512d fy_c_col = _mm512_set1_pd(s.fy * s.c_col),
                fy_c_row = _mm512_set1_pd(s.fy * s.c_row);
  const __m512d fy_c_w = _mm512_set1_pd(s.fy * s.c_w);
  const __m512d inv_diagonal = _mm512_set1_pd(s.inv_diagonal);
  const __m512d one = _mm512_set1_pd(1.0), zero = _mm512_setzero_pd();
  const __m512d relative_tolerance = _mm512_set1_pd(1e-10);
  __m512d lower = zero, estimate = zero;
  for (std::size_t i = begin; i < end; i += kLanes) {
    const __m512d c0 = _mm512_loadu_pd(&tiles.col_mid[i]), r0 = _mm512_loadu_pd(&tiles.row_mid[i]);
    const __m512d w0 = _mm512_loadu_pd(&tiles.w_mid[i]);
    const __m512d hc = _mm512_loadu_pd(&tiles.col_half[i]);
    const __m512d hr = _mm512_loadu_pd(&tiles.row_half[i]);
    const __m512d hw = _mm512_loadu_pd(&tiles.w_half[i]);
    const __m512d count = _mm512_loadu_pd(&tiles.count[i]);
    const __m512d a0 =
        _mm512_fmadd_pd(a_col, c0, _mm512_fmadd_pd(a_row, r0, _mm512_fmadd_pd(a_w, w0, a_1)));
    const __m512d cc0 =
        _mm512_fmadd_pd(c_col, c0, _mm512_fmadd_pd(c_row, r0, _mm512_fmadd_pd(c_w, w0, c_1)));
    const __m512d b0 =
        _mm512_fmadd_pd(b_col, c0, _mm512_fmadd_pd(b_row, r0, _mm512_fmadd_pd(b_w, w0, b_1)));
    const __m512d b_half =
        _mm512_fmadd_pd(abs_b_col, hc, _mm512_fmadd_pd(abs_b_row, hr, _mm512_mul_pd(abs_b_w, hw)));
    const __m512d cx_c = _mm512_sub_pd(cx, c0), cy_r = _mm512_sub_pd(cy, r0);
    const __m512d nu0 = _mm512_fmadd_pd(fx, a0, _mm512_mul_pd(cx_c, b0));
    const __m512d nv0 = _mm512_fmadd_pd(fy, cc0, _mm512_mul_pd(cy_r, b0));
    const __m512d abs_b0 = _mm512_abs_pd(b0);
    const __m512d magnitude = _mm512_fmadd_pd(
        _mm512_add_pd(_mm512_add_pd(_mm512_abs_pd(cx_c), _mm512_abs_pd(cy_r)), one), abs_b0,
        _mm512_fmadd_pd(fx, _mm512_abs_pd(a0), _mm512_mul_pd(fy, _mm512_abs_pd(cc0))));
    const __m512d tolerance = _mm512_mul_pd(relative_tolerance, magnitude);
    __m512d nu_half = _mm512_fmadd_pd(hc, b_half, tolerance);
    nu_half = _mm512_fmadd_pd(
        _mm512_abs_pd(_mm512_sub_pd(_mm512_fmadd_pd(cx_c, b_col, fx_a_col), b0)), hc, nu_half);
    nu_half = _mm512_fmadd_pd(_mm512_abs_pd(_mm512_fmadd_pd(cx_c, b_row, fx_a_row)), hr, nu_half);
    nu_half = _mm512_fmadd_pd(_mm512_abs_pd(_mm512_fmadd_pd(cx_c, b_w, fx_a_w)), hw, nu_half);
    __m512d nv_half = _mm512_fmadd_pd(hr, b_half, tolerance);
    nv_half = _mm512_fmadd_pd(_mm512_abs_pd(_mm512_fmadd_pd(cy_r, b_col, fy_c_col)), hc, nv_half);
    nv_half = _mm512_fmadd_pd(
        _mm512_abs_pd(_mm512_sub_pd(_mm512_fmadd_pd(cy_r, b_row, fy_c_row), b0)), hr, nv_half);
    nv_half = _mm512_fmadd_pd(_mm512_abs_pd(_mm512_fmadd_pd(cy_r, b_w, fy_c_w)), hw, nv_half);
    // Estimate: the centre's e (NaN -> 1 by the min's second operand).
    const __m512d centre = _mm512_sqrt_pd(_mm512_fmadd_pd(nu0, nu0, _mm512_mul_pd(nv0, nv0)));
    const __m512d e_centre =
        _mm512_min_pd(_mm512_mul_pd(_mm512_div_pd(centre, abs_b0), inv_diagonal), one);
    estimate = _mm512_fmadd_pd(count, e_centre, estimate);
    // Bound: max(x, 0) gives 0 for a NaN x (second operand).
    const __m512d gap_u = _mm512_max_pd(_mm512_sub_pd(_mm512_abs_pd(nu0), nu_half), zero);
    const __m512d gap_v = _mm512_max_pd(_mm512_sub_pd(_mm512_abs_pd(nv0), nv_half), zero);
    const __m512d gap = _mm512_sqrt_pd(_mm512_fmadd_pd(gap_u, gap_u, _mm512_mul_pd(gap_v, gap_v)));
    const __m512d e = _mm512_min_pd(
        _mm512_mul_pd(_mm512_div_pd(gap, _mm512_add_pd(abs_b0, b_half)), inv_diagonal), one);
    const __mmask8 keeps_sign = _mm512_cmp_pd_mask(abs_b0, b_half, _CMP_GT_OQ);
    lower = _mm512_mask3_fmadd_pd(count, e, lower, keeps_sign);
  }
  alignas(64) double l[8], m[8];
  _mm512_store_pd(l, lower);
  _mm512_store_pd(m, estimate);
  NoveltyBound out;
  out.lower_bound = ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
  out.estimate = ((m[0] + m[1]) + (m[2] + m[3])) + ((m[4] + m[5]) + (m[6] + m[7]));
  return out;
}
#pragma GCC diagnostic pop

__attribute__((target("avx2,fma"))) inline __m256d Abs(__m256d x) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
}

__attribute__((target("avx2,fma"))) NoveltyBound BoundAvx2(const NoveltyTiles& tiles,
                                                           std::size_t begin, std::size_t end,
                                                           const NoveltyBoundSetup& s) {
  const __m256d a_col = _mm256_set1_pd(s.a_col), a_row = _mm256_set1_pd(s.a_row);
  const __m256d a_w = _mm256_set1_pd(s.a_w), a_1 = _mm256_set1_pd(s.a_1);
  const __m256d c_col = _mm256_set1_pd(s.c_col), c_row = _mm256_set1_pd(s.c_row);
  const __m256d c_w = _mm256_set1_pd(s.c_w), c_1 = _mm256_set1_pd(s.c_1);
  const __m256d b_col = _mm256_set1_pd(s.b_col), b_row = _mm256_set1_pd(s.b_row);
  const __m256d b_w = _mm256_set1_pd(s.b_w), b_1 = _mm256_set1_pd(s.b_1);
  const __m256d abs_b_col = _mm256_set1_pd(std::fabs(s.b_col));
  const __m256d abs_b_row = _mm256_set1_pd(std::fabs(s.b_row));
  const __m256d abs_b_w = _mm256_set1_pd(std::fabs(s.b_w));
  const __m256d fx = _mm256_set1_pd(s.fx), fy = _mm256_set1_pd(s.fy);
  const __m256d cx = _mm256_set1_pd(s.cx), cy = _mm256_set1_pd(s.cy);
  const __m256d fx_a_col = _mm256_set1_pd(s.fx * s.a_col),
                fx_a_row = _mm256_set1_pd(s.fx * s.a_row);
  const __m256d fx_a_w = _mm256_set1_pd(s.fx * s.a_w);
  const __m256d fy_c_col = _mm256_set1_pd(s.fy * s.c_col),
                fy_c_row = _mm256_set1_pd(s.fy * s.c_row);
  const __m256d fy_c_w = _mm256_set1_pd(s.fy * s.c_w);
  const __m256d inv_diagonal = _mm256_set1_pd(s.inv_diagonal);
  const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
  const __m256d relative_tolerance = _mm256_set1_pd(1e-10);
  __m256d lower = zero, estimate = zero;
  for (std::size_t i = begin; i < end; i += 4) {
    const __m256d c0 = _mm256_loadu_pd(&tiles.col_mid[i]), r0 = _mm256_loadu_pd(&tiles.row_mid[i]);
    const __m256d w0 = _mm256_loadu_pd(&tiles.w_mid[i]);
    const __m256d hc = _mm256_loadu_pd(&tiles.col_half[i]);
    const __m256d hr = _mm256_loadu_pd(&tiles.row_half[i]);
    const __m256d hw = _mm256_loadu_pd(&tiles.w_half[i]);
    const __m256d count = _mm256_loadu_pd(&tiles.count[i]);
    const __m256d a0 =
        _mm256_fmadd_pd(a_col, c0, _mm256_fmadd_pd(a_row, r0, _mm256_fmadd_pd(a_w, w0, a_1)));
    const __m256d cc0 =
        _mm256_fmadd_pd(c_col, c0, _mm256_fmadd_pd(c_row, r0, _mm256_fmadd_pd(c_w, w0, c_1)));
    const __m256d b0 =
        _mm256_fmadd_pd(b_col, c0, _mm256_fmadd_pd(b_row, r0, _mm256_fmadd_pd(b_w, w0, b_1)));
    const __m256d b_half =
        _mm256_fmadd_pd(abs_b_col, hc, _mm256_fmadd_pd(abs_b_row, hr, _mm256_mul_pd(abs_b_w, hw)));
    const __m256d cx_c = _mm256_sub_pd(cx, c0), cy_r = _mm256_sub_pd(cy, r0);
    const __m256d nu0 = _mm256_fmadd_pd(fx, a0, _mm256_mul_pd(cx_c, b0));
    const __m256d nv0 = _mm256_fmadd_pd(fy, cc0, _mm256_mul_pd(cy_r, b0));
    const __m256d abs_b0 = Abs(b0);
    const __m256d magnitude =
        _mm256_fmadd_pd(_mm256_add_pd(_mm256_add_pd(Abs(cx_c), Abs(cy_r)), one), abs_b0,
                        _mm256_fmadd_pd(fx, Abs(a0), _mm256_mul_pd(fy, Abs(cc0))));
    const __m256d tolerance = _mm256_mul_pd(relative_tolerance, magnitude);
    __m256d nu_half = _mm256_fmadd_pd(hc, b_half, tolerance);
    nu_half = _mm256_fmadd_pd(Abs(_mm256_sub_pd(_mm256_fmadd_pd(cx_c, b_col, fx_a_col), b0)), hc,
                              nu_half);
    nu_half = _mm256_fmadd_pd(Abs(_mm256_fmadd_pd(cx_c, b_row, fx_a_row)), hr, nu_half);
    nu_half = _mm256_fmadd_pd(Abs(_mm256_fmadd_pd(cx_c, b_w, fx_a_w)), hw, nu_half);
    __m256d nv_half = _mm256_fmadd_pd(hr, b_half, tolerance);
    nv_half = _mm256_fmadd_pd(Abs(_mm256_fmadd_pd(cy_r, b_col, fy_c_col)), hc, nv_half);
    nv_half = _mm256_fmadd_pd(Abs(_mm256_sub_pd(_mm256_fmadd_pd(cy_r, b_row, fy_c_row), b0)), hr,
                              nv_half);
    nv_half = _mm256_fmadd_pd(Abs(_mm256_fmadd_pd(cy_r, b_w, fy_c_w)), hw, nv_half);
    const __m256d centre = _mm256_sqrt_pd(_mm256_fmadd_pd(nu0, nu0, _mm256_mul_pd(nv0, nv0)));
    const __m256d e_centre =
        _mm256_min_pd(_mm256_mul_pd(_mm256_div_pd(centre, abs_b0), inv_diagonal), one);
    estimate = _mm256_fmadd_pd(count, e_centre, estimate);
    const __m256d gap_u = _mm256_max_pd(_mm256_sub_pd(Abs(nu0), nu_half), zero);
    const __m256d gap_v = _mm256_max_pd(_mm256_sub_pd(Abs(nv0), nv_half), zero);
    const __m256d gap = _mm256_sqrt_pd(_mm256_fmadd_pd(gap_u, gap_u, _mm256_mul_pd(gap_v, gap_v)));
    const __m256d e = _mm256_min_pd(
        _mm256_mul_pd(_mm256_div_pd(gap, _mm256_add_pd(abs_b0, b_half)), inv_diagonal), one);
    const __m256d keeps_sign = _mm256_cmp_pd(abs_b0, b_half, _CMP_GT_OQ);
    lower = _mm256_add_pd(lower, _mm256_and_pd(_mm256_mul_pd(count, e), keeps_sign));
  }
  alignas(32) double l[4], m[4];
  _mm256_store_pd(l, lower);
  _mm256_store_pd(m, estimate);
  NoveltyBound out;
  out.lower_bound = (l[0] + l[1]) + (l[2] + l[3]);
  out.estimate = (m[0] + m[1]) + (m[2] + m[3]);
  return out;
}

}  // namespace

void MakeNoveltyTiles(DepthView depth_mm, int fine_px, int factor, NoveltyTiles* fine,
                      NoveltyTiles* coarse) {
  const int tiles_x = (depth_mm.width + fine_px - 1) / fine_px;
  const int tiles_y = (depth_mm.height + fine_px - 1) / fine_px;
  std::vector<TileBox> boxes(static_cast<std::size_t>(tiles_x) * tiles_y);
  const bool fast_chunks =  // AVX2 implies SSE4.1
      pose_novelty_internal::ActiveSimdWidth() != SimdWidth::kScalar;
  // 8-pixel tiles a whole tile at once; the right edge's narrower tiles row by row below.
  const bool whole_tiles = fast_chunks && fine_px == 8;
  const int whole_x = whole_tiles ? depth_mm.width / 8 : 0;
  std::vector<std::uint16_t> lanes;
  for (int ty = 0; ty < tiles_y && whole_x > 0; ++ty) {
    const int rows = std::min(8, depth_mm.height - ty * 8);
    TileBox* box_row = &boxes[static_cast<std::size_t>(ty) * tiles_x];
    const int tx = whole_x / 2 * 2;
    ScanBandPairsAvx2(depth_mm.pixels.data(), depth_mm.width, whole_x / 2, ty * 8, rows, lanes,
                      box_row);
    if (tx < whole_x) {
      box_row[tx] = ScanTileSse41(depth_mm.pixels.data(), depth_mm.width, tx * 8, ty * 8, rows);
    }
  }
  for (int row = 0; row < depth_mm.height; ++row) {
    TileBox* box_row = &boxes[static_cast<std::size_t>(row / fine_px) * tiles_x];
    const std::uint16_t* pixels = &depth_mm.pixels[static_cast<std::size_t>(row) * depth_mm.width];
    for (int tx = whole_x; tx < tiles_x; ++tx) {
      // This row's part of the tile, then merged into the tile's box.
      const int begin = tx * fine_px, end = std::min(begin + fine_px, depth_mm.width);
      const TileBox part = fast_chunks && end - begin == 8 ? ScanEightSse41(pixels, begin, row)
                                                           : ScanChunk(pixels, begin, end, row);
      if (part.count > 0) Merge(box_row[tx], part);
    }
  }
  const int coarse_x = (tiles_x + factor - 1) / factor, coarse_y = (tiles_y + factor - 1) / factor;
  std::vector<TileBox> merged(static_cast<std::size_t>(coarse_x) * coarse_y);
  Reserve(boxes.size() + kLanes * tiles_y, fine);
  Reserve(merged.size() + kLanes, coarse);
  fine->band_first.reserve(static_cast<std::size_t>(tiles_y) + 1);
  for (int ty = 0; ty < tiles_y; ++ty) {
    fine->band_first.push_back(static_cast<int>(fine->size()));
    for (int tx = 0; tx < tiles_x; ++tx) {
      const TileBox& box = boxes[static_cast<std::size_t>(ty) * tiles_x + tx];
      if (box.count == 0) continue;
      Append(box, fine);
      Merge(merged[static_cast<std::size_t>(ty / factor) * coarse_x + tx / factor], box);
    }
    Pad(fine);
  }
  fine->band_first.push_back(static_cast<int>(fine->size()));
  for (const TileBox& box : merged) {
    if (box.count > 0) Append(box, coarse);
  }
  Pad(coarse);
}

NoveltyBoundSetup MakeNoveltyBoundSetup(const Eigen::Isometry3d& cam_hat_from_cam,
                                        const Intrinsics& k, double inv_diagonal) {
  const Eigen::Matrix3d& r = cam_hat_from_cam.linear();
  const Eigen::Vector3d& t = cam_hat_from_cam.translation();
  NoveltyBoundSetup s{};
  double* rows[3][4] = {{&s.a_col, &s.a_row, &s.a_w, &s.a_1},
                        {&s.c_col, &s.c_row, &s.c_w, &s.c_1},
                        {&s.b_col, &s.b_row, &s.b_w, &s.b_1}};
  for (int i = 0; i < 3; ++i) {
    *rows[i][0] = r(i, 0) / k.fx;
    *rows[i][1] = r(i, 1) / k.fy;
    *rows[i][2] = t(i);
    *rows[i][3] = r(i, 2) - r(i, 0) * k.cx / k.fx - r(i, 1) * k.cy / k.fy;
  }
  s.fx = k.fx;
  s.fy = k.fy;
  s.cx = k.cx;
  s.cy = k.cy;
  s.inv_diagonal = inv_diagonal;
  return s;
}

NoveltyBound BoundTiles(const NoveltyTiles& tiles, std::size_t begin, std::size_t end,
                        const NoveltyBoundSetup& setup) {
  switch (pose_novelty_internal::ActiveSimdWidth()) {
    case SimdWidth::kAvx512:
      return BoundAvx512(tiles, begin, end, setup);
    case SimdWidth::kAvx2:
      return BoundAvx2(tiles, begin, end, setup);
    case SimdWidth::kScalar:
      break;
  }
  return BoundScalar(tiles, begin, end, setup);
}

}  // namespace rio10
