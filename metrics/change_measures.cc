#include "metrics/change_measures.h"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "metrics/base/simd.h"

namespace rio10 {
namespace {

template <typename A, typename B>
void CheckSameSize(const ImageView<A>& a, const ImageView<B>& b, const char* what) {
  if (a.width != b.width || a.height != b.height ||
      a.pixels.size() != static_cast<std::size_t>(a.width) * a.height ||
      b.pixels.size() != static_cast<std::size_t>(b.width) * b.height) {
    throw std::invalid_argument(std::string(what) + ": images of different sizes (" +
                                std::to_string(a.width) + "x" + std::to_string(a.height) + " vs " +
                                std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
  }
}

// Per-channel sums and the totals (over the 3 channels) of the squares and the cross products,
// exact in 64-bit integers (540 x 960 x 3 x 255^2 is far below 2^63). Only integers are summed,
// so the order does not matter: the SSE2 kernel below gives the same values as a plain loop.
struct Moments {
  std::array<std::int64_t, 3> sum_i{}, sum_t{};
  std::int64_t sum2_i = 0, sum2_t = 0, cross = 0;
};

void AddScalar(Moments& m, const Rgb8* image, const Rgb8* templ, std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    const Rgb8 a = image[k], b = templ[k];
    const std::int64_t ca[3] = {a.r, a.g, a.b}, cb[3] = {b.r, b.g, b.b};
    for (int c = 0; c < 3; ++c) {
      m.sum_i[c] += ca[c];
      m.sum_t[c] += cb[c];
      m.sum2_i += ca[c] * ca[c];
      m.sum2_t += cb[c] * cb[c];
      m.cross += ca[c] * cb[c];
    }
  }
}

// 16 pixels (48 bytes, three vectors) a step. Byte j of a step is channel j % 3; widened to
// 16 bits, the low half of vector 0 and the high half of vector 1 hold channels 0 1 2 0 1 2 0 1,
// (1 hi, 2 lo) and (2 hi, 0 lo) the two rotations of that: three 16-bit per-lane sums an image,
// each taking 2 x 255 a step, flushed every 128 steps. Squares and cross products pair up in
// pmaddwd (totals over channels are all that is needed), at most 6 x 2 x 255^2 a lane a step.
constexpr std::size_t kStepPx = 16;
constexpr std::size_t kStepsPerFlush = 128;

void AddSse2(Moments& m, const Rgb8* image, const Rgb8* templ, std::size_t steps) {
  const auto* a_bytes = reinterpret_cast<const unsigned char*>(image);
  const auto* b_bytes = reinterpret_cast<const unsigned char*>(templ);
  const __m128i zero = _mm_setzero_si128();
  for (std::size_t begin = 0; begin < steps; begin += kStepsPerFlush) {
    const std::size_t end = std::min(steps, begin + kStepsPerFlush);
    __m128i lin_a[3] = {zero, zero, zero}, lin_b[3] = {zero, zero, zero};
    __m128i sq_a = zero, sq_b = zero, cross = zero;
    for (std::size_t step = begin; step < end; ++step) {
      const std::size_t at = step * kStepPx * 3;
      __m128i lo_a[3], hi_a[3], lo_b[3], hi_b[3];
      for (int v = 0; v < 3; ++v) {
        const __m128i va = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a_bytes + at + 16 * v));
        const __m128i vb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b_bytes + at + 16 * v));
        lo_a[v] = _mm_unpacklo_epi8(va, zero);
        hi_a[v] = _mm_unpackhi_epi8(va, zero);
        lo_b[v] = _mm_unpacklo_epi8(vb, zero);
        hi_b[v] = _mm_unpackhi_epi8(vb, zero);
        sq_a = _mm_add_epi32(sq_a, _mm_add_epi32(_mm_madd_epi16(lo_a[v], lo_a[v]),
                                                 _mm_madd_epi16(hi_a[v], hi_a[v])));
        sq_b = _mm_add_epi32(sq_b, _mm_add_epi32(_mm_madd_epi16(lo_b[v], lo_b[v]),
                                                 _mm_madd_epi16(hi_b[v], hi_b[v])));
        cross = _mm_add_epi32(cross, _mm_add_epi32(_mm_madd_epi16(lo_a[v], lo_b[v]),
                                                   _mm_madd_epi16(hi_a[v], hi_b[v])));
      }
      for (int r = 0; r < 3; ++r) {  // rotation r: lanes hold channels (j + r) % 3
        lin_a[r] = _mm_add_epi16(lin_a[r], _mm_add_epi16(lo_a[r], hi_a[(r + 1) % 3]));
        lin_b[r] = _mm_add_epi16(lin_b[r], _mm_add_epi16(lo_b[r], hi_b[(r + 1) % 3]));
      }
    }
    alignas(16) std::uint16_t lanes_a[3][8], lanes_b[3][8];
    alignas(16) std::uint32_t sq_lanes_a[4], sq_lanes_b[4], cross_lanes[4];
    for (int r = 0; r < 3; ++r) {
      _mm_store_si128(reinterpret_cast<__m128i*>(lanes_a[r]), lin_a[r]);
      _mm_store_si128(reinterpret_cast<__m128i*>(lanes_b[r]), lin_b[r]);
      for (int j = 0; j < 8; ++j) {
        m.sum_i[(j + r) % 3] += lanes_a[r][j];
        m.sum_t[(j + r) % 3] += lanes_b[r][j];
      }
    }
    _mm_store_si128(reinterpret_cast<__m128i*>(sq_lanes_a), sq_a);
    _mm_store_si128(reinterpret_cast<__m128i*>(sq_lanes_b), sq_b);
    _mm_store_si128(reinterpret_cast<__m128i*>(cross_lanes), cross);
    for (int j = 0; j < 4; ++j) {
      m.sum2_i += sq_lanes_a[j];
      m.sum2_t += sq_lanes_b[j];
      m.cross += cross_lanes[j];
    }
  }
}

// The same 16 pixels a step with AVX2: each 16-byte third of the step widened whole
// (vpmovzxbw), so lane j of third v is channel (v + j) % 3; one 16-bit sum a third, at most
// 255 a lane a step (flushed every 256 steps), squares and cross products by vpmaddwd.
constexpr std::size_t kStepsPerFlushAvx2 = 256;

__attribute__((target("avx2"))) std::int64_t LaneSumAvx2(__m256i lanes, bool sixteen_bit) {
  alignas(32) std::uint16_t values16[16];
  alignas(32) std::uint32_t values32[8];
  std::int64_t sum = 0;
  if (sixteen_bit) {
    _mm256_store_si256(reinterpret_cast<__m256i*>(values16), lanes);
    for (const std::uint16_t v : values16) sum += v;
  } else {
    _mm256_store_si256(reinterpret_cast<__m256i*>(values32), lanes);
    for (const std::uint32_t v : values32) sum += v;
  }
  return sum;
}

__attribute__((target("avx2"))) void AddAvx2(Moments& m, const Rgb8* image, const Rgb8* templ,
                                             std::size_t steps) {
  const auto* a_bytes = reinterpret_cast<const unsigned char*>(image);
  const auto* b_bytes = reinterpret_cast<const unsigned char*>(templ);
  const __m256i zero = _mm256_setzero_si256();
  for (std::size_t begin = 0; begin < steps; begin += kStepsPerFlushAvx2) {
    const std::size_t end = std::min(steps, begin + kStepsPerFlushAvx2);
    __m256i lin_a[3] = {zero, zero, zero}, lin_b[3] = {zero, zero, zero};
    __m256i sq_a = zero, sq_b = zero, cross = zero;
    for (std::size_t step = begin; step < end; ++step) {
      const std::size_t at = step * kStepPx * 3;
      for (int v = 0; v < 3; ++v) {
        const __m256i x = _mm256_cvtepu8_epi16(
            _mm_loadu_si128(reinterpret_cast<const __m128i*>(a_bytes + at + 16 * v)));
        const __m256i y = _mm256_cvtepu8_epi16(
            _mm_loadu_si128(reinterpret_cast<const __m128i*>(b_bytes + at + 16 * v)));
        lin_a[v] = _mm256_add_epi16(lin_a[v], x);
        lin_b[v] = _mm256_add_epi16(lin_b[v], y);
        sq_a = _mm256_add_epi32(sq_a, _mm256_madd_epi16(x, x));
        sq_b = _mm256_add_epi32(sq_b, _mm256_madd_epi16(y, y));
        cross = _mm256_add_epi32(cross, _mm256_madd_epi16(x, y));
      }
    }
    for (int v = 0; v < 3; ++v) {
      alignas(32) std::uint16_t lanes_a[16], lanes_b[16];
      _mm256_store_si256(reinterpret_cast<__m256i*>(lanes_a), lin_a[v]);
      _mm256_store_si256(reinterpret_cast<__m256i*>(lanes_b), lin_b[v]);
      for (int j = 0; j < 16; ++j) {
        m.sum_i[(v + j) % 3] += lanes_a[j];
        m.sum_t[(v + j) % 3] += lanes_b[j];
      }
    }
    m.sum2_i += LaneSumAvx2(sq_a, false);
    m.sum2_t += LaneSumAvx2(sq_b, false);
    m.cross += LaneSumAvx2(cross, false);
  }
}

std::atomic<int> simd_cap{-1};

bool UseAvx2() {
  return SimdWidthCappedAt(simd_cap.load(std::memory_order_relaxed)) >= SimdWidth::kAvx2;
}

Moments ComputeMoments(ImageView<Rgb8> image, ImageView<Rgb8> templ) {
  static_assert(sizeof(Rgb8) == 3, "the kernel reads pixels as packed RGB bytes");
  Moments m;
  const std::size_t n = image.pixels.size(), steps = n / kStepPx;
  if (UseAvx2()) {
    AddAvx2(m, image.pixels.data(), templ.pixels.data(), steps);
  } else {
    AddSse2(m, image.pixels.data(), templ.pixels.data(), steps);
  }
  AddScalar(m, image.pixels.data() + steps * kStepPx, templ.pixels.data() + steps * kStepPx,
            n - steps * kStepPx);
  return m;
}

// OpenCV's final normalisation step (templmatch.cpp, common_matchTemplate).
double Normalise(double num, double diff2, double wnd_sum2, double templ_norm, bool sqdiff) {
  const double t =
      diff2 <= std::min(0.5, 10 * FLT_EPSILON * wnd_sum2) ? 0.0 : std::sqrt(diff2) * templ_norm;
  if (std::fabs(num) < t) return num / t;
  if (std::fabs(num) < t * 1.125) return num > 0 ? 1.0 : -1.0;
  return sqdiff ? 1.0 : 0.0;
}

double NssdOfMoments(const Moments& m) {
  const std::int64_t s2i = m.sum2_i, s2t = m.sum2_t, cross = m.cross;
  const double num = static_cast<double>(s2i + s2t - 2 * cross);  // exact sum (I - I')^2
  const double value = Normalise(num, static_cast<double>(s2i), static_cast<double>(s2i),
                                 std::sqrt(static_cast<double>(s2t)), /*sqdiff=*/true);
  return std::clamp(value, 0.0, 1.0);
}

double NccoeffOfMoments(const Moments& m, std::size_t pixels) {
  const double n = static_cast<double>(pixels);
  if (n == 0) return 1.0;
  // Centred sums n * sum(x~ y~) = n * sum(xy) - sum(x) sum(y) (summed over the channels),
  // exact in 128-bit integers.
  const auto n128 = static_cast<__int128>(pixels);
  __int128 num_n = static_cast<__int128>(m.cross) * n128;
  __int128 var_i_n = static_cast<__int128>(m.sum2_i) * n128;
  __int128 var_t_n = static_cast<__int128>(m.sum2_t) * n128;
  for (int c = 0; c < 3; ++c) {
    num_n -= static_cast<__int128>(m.sum_i[c]) * m.sum_t[c];
    var_i_n -= static_cast<__int128>(m.sum_i[c]) * m.sum_i[c];
    var_t_n -= static_cast<__int128>(m.sum_t[c]) * m.sum_t[c];
  }
  const std::int64_t s2i = m.sum2_i;
  const double templ_var = static_cast<double>(var_t_n) / n;  // sum of squared deviations
  // OpenCV: templNorm = sum of per-channel variances (sdv^2) < DBL_EPSILON -> all ones.
  if (templ_var / n < DBL_EPSILON) return 1.0;
  const double num = static_cast<double>(num_n) / n;
  const double diff2 = std::max(static_cast<double>(var_i_n) / n, 0.0);
  return Normalise(num, diff2, static_cast<double>(s2i), std::sqrt(templ_var), /*sqdiff=*/false);
}

// Lane counters and sums of the SSE2 loops below, flushed to 64 bits every kCountSteps steps
// (a 16-bit lane then holds at most 4096, a 32-bit lane at most 4096 x 65535).
constexpr std::size_t kCountSteps = 4096;

std::int64_t LaneSum16(__m128i lanes) {
  alignas(16) std::uint16_t values[8];
  _mm_store_si128(reinterpret_cast<__m128i*>(values), lanes);
  std::int64_t sum = 0;
  for (const std::uint16_t v : values) sum += v;
  return sum;
}

std::int64_t LaneSum32(__m128i lanes) {
  alignas(16) std::uint32_t values[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(values), lanes);
  std::int64_t sum = 0;
  for (const std::uint32_t v : values) sum += v;
  return sum;
}

// SemanticChange's and GeometricChangeMm's loops 16 pixels a step with AVX2, the same counts
// and sums; return how many pixels they did (a multiple of 16).
__attribute__((target("avx2"))) std::size_t CountIdsAvx2(const std::uint16_t* a,
                                                         const std::uint16_t* b, std::size_t n,
                                                         std::int64_t& both, std::int64_t& differ) {
  const __m256i zero = _mm256_setzero_si256(), all = _mm256_set1_epi16(-1);
  const std::size_t whole = n - n % 16;
  for (std::size_t k = 0; k < whole;) {
    const std::size_t end = std::min(whole, k + 16 * kCountSteps);
    __m256i both_lanes = zero, differ_lanes = zero;
    for (; k < end; k += 16) {
      const __m256i va = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + k));
      const __m256i vb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + k));
      const __m256i none =
          _mm256_or_si256(_mm256_cmpeq_epi16(va, zero), _mm256_cmpeq_epi16(vb, zero));
      const __m256i same = _mm256_or_si256(none, _mm256_cmpeq_epi16(va, vb));
      both_lanes = _mm256_sub_epi16(both_lanes, _mm256_andnot_si256(none, all));
      differ_lanes = _mm256_sub_epi16(differ_lanes, _mm256_andnot_si256(same, all));
    }
    both += LaneSumAvx2(both_lanes, true);
    differ += LaneSumAvx2(differ_lanes, true);
  }
  return whole;
}

__attribute__((target("avx2"))) std::size_t SumDepthDifferencesAvx2(const std::uint16_t* a,
                                                                    const std::uint16_t* b,
                                                                    std::size_t n,
                                                                    std::int64_t& both,
                                                                    std::int64_t& sum_abs_mm) {
  const __m256i zero = _mm256_setzero_si256(), all = _mm256_set1_epi16(-1);
  const std::size_t whole = n - n % 16;
  for (std::size_t k = 0; k < whole;) {
    const std::size_t end = std::min(whole, k + 16 * kCountSteps);
    __m256i both_lanes = zero, sum_lo = zero, sum_hi = zero;
    for (; k < end; k += 16) {
      const __m256i va = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + k));
      const __m256i vb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + k));
      const __m256i none =
          _mm256_or_si256(_mm256_cmpeq_epi16(va, zero), _mm256_cmpeq_epi16(vb, zero));
      const __m256i diff = _mm256_andnot_si256(
          none, _mm256_or_si256(_mm256_subs_epu16(va, vb), _mm256_subs_epu16(vb, va)));
      both_lanes = _mm256_sub_epi16(both_lanes, _mm256_andnot_si256(none, all));
      sum_lo = _mm256_add_epi32(sum_lo, _mm256_unpacklo_epi16(diff, zero));
      sum_hi = _mm256_add_epi32(sum_hi, _mm256_unpackhi_epi16(diff, zero));
    }
    both += LaneSumAvx2(both_lanes, true);
    sum_abs_mm += LaneSumAvx2(sum_lo, false) + LaneSumAvx2(sum_hi, false);
  }
  return whole;
}

}  // namespace

namespace change_measures_internal {
void LimitSimdForTesting(int level) { simd_cap.store(level); }
}  // namespace change_measures_internal

double Nssd(ImageView<Rgb8> image, ImageView<Rgb8> templ) {
  CheckSameSize(image, templ, "Nssd");
  return NssdOfMoments(ComputeMoments(image, templ));
}

double Nccoeff(ImageView<Rgb8> image, ImageView<Rgb8> templ) {
  CheckSameSize(image, templ, "Nccoeff");
  return NccoeffOfMoments(ComputeMoments(image, templ), image.pixels.size());
}

ColorChange NssdAndNccoeff(ImageView<Rgb8> image, ImageView<Rgb8> templ) {
  CheckSameSize(image, templ, "NssdAndNccoeff");
  const Moments m = ComputeMoments(image, templ);
  return {NssdOfMoments(m), NccoeffOfMoments(m, image.pixels.size())};
}

double SemanticChange(ImageView<std::uint16_t> instance_ids, ImageView<std::uint16_t> ref_ids) {
  CheckSameSize(instance_ids, ref_ids, "SemanticChange");
  const std::uint16_t* a = instance_ids.pixels.data();
  const std::uint16_t* b = ref_ids.pixels.data();
  const std::size_t n = instance_ids.pixels.size();
  // Counts (integers, any order): 8 pixels a step, 16-bit lane counters flushed every
  // kCountSteps steps (each lane counts at most one a step).
  std::int64_t both = 0, differ = 0;
  const __m128i zero = _mm_setzero_si128();
  std::size_t k = UseAvx2() ? CountIdsAvx2(a, b, n, both, differ) : 0;
  while (k + 8 <= n) {
    const std::size_t end = std::min(n - n % 8, k + 8 * kCountSteps);
    __m128i both_lanes = zero, differ_lanes = zero;
    for (; k < end; k += 8) {
      const __m128i va = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + k));
      const __m128i vb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + k));
      const __m128i none = _mm_or_si128(_mm_cmpeq_epi16(va, zero), _mm_cmpeq_epi16(vb, zero));
      const __m128i same = _mm_or_si128(none, _mm_cmpeq_epi16(va, vb));
      both_lanes = _mm_sub_epi16(both_lanes, _mm_andnot_si128(none, _mm_set1_epi16(-1)));
      differ_lanes = _mm_sub_epi16(differ_lanes, _mm_andnot_si128(same, _mm_set1_epi16(-1)));
    }
    both += LaneSum16(both_lanes);
    differ += LaneSum16(differ_lanes);
  }
  for (; k < n; ++k) {
    if (a[k] == 0 || b[k] == 0) continue;
    ++both;
    differ += a[k] != b[k];
  }
  return both == 0 ? std::numeric_limits<double>::quiet_NaN()
                   : static_cast<double>(differ) / static_cast<double>(both);
}

double GeometricChangeMm(DepthView depth_mm, DepthView ref_depth_mm) {
  CheckSameSize(depth_mm, ref_depth_mm, "GeometricChangeMm");
  const std::uint16_t* a = depth_mm.pixels.data();
  const std::uint16_t* b = ref_depth_mm.pixels.data();
  const std::size_t n = depth_mm.pixels.size();
  // |a - b| of valid pairs, 8 a step, into 32-bit lanes (at most 65535 a lane a step).
  std::int64_t both = 0, sum_abs_mm = 0;
  const __m128i zero = _mm_setzero_si128();
  std::size_t k = UseAvx2() ? SumDepthDifferencesAvx2(a, b, n, both, sum_abs_mm) : 0;
  while (k + 8 <= n) {
    const std::size_t end = std::min(n - n % 8, k + 8 * kCountSteps);
    __m128i both_lanes = zero, sum_lo = zero, sum_hi = zero;
    for (; k < end; k += 8) {
      const __m128i va = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + k));
      const __m128i vb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + k));
      const __m128i none = _mm_or_si128(_mm_cmpeq_epi16(va, zero), _mm_cmpeq_epi16(vb, zero));
      const __m128i diff =
          _mm_andnot_si128(none, _mm_or_si128(_mm_subs_epu16(va, vb), _mm_subs_epu16(vb, va)));
      both_lanes = _mm_sub_epi16(both_lanes, _mm_andnot_si128(none, _mm_set1_epi16(-1)));
      sum_lo = _mm_add_epi32(sum_lo, _mm_unpacklo_epi16(diff, zero));
      sum_hi = _mm_add_epi32(sum_hi, _mm_unpackhi_epi16(diff, zero));
    }
    both += LaneSum16(both_lanes);
    sum_abs_mm += LaneSum32(sum_lo) + LaneSum32(sum_hi);
  }
  for (; k < n; ++k) {
    const int da = a[k], db = b[k];
    if (da == 0 || db == 0) continue;
    ++both;
    sum_abs_mm += std::abs(da - db);
  }
  return both == 0 ? std::numeric_limits<double>::quiet_NaN()
                   : static_cast<double>(sum_abs_mm) / static_cast<double>(both);
}

}  // namespace rio10
