#include "metrics/variance_of_laplacian.h"

#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>

#include "metrics/base/simd.h"

namespace rio10 {
namespace {

// cv::borderInterpolate for BORDER_REFLECT_101 with one pixel of overhang
// (gfedcb|abcdefgh|gfedcba).
int Reflect101(int index, int length) {
  if (length == 1) return 0;
  if (index < 0) return -index;
  if (index >= length) return 2 * length - 2 - index;
  return index;
}

constexpr int kR = 9798, kG = 19235, kB = 3735, kShift = 15;

std::uint8_t Grey(Rgb8 p) {
  return static_cast<std::uint8_t>((p.r * kR + p.g * kG + p.b * kB + (1 << (kShift - 1))) >>
                                   kShift);
}

// pshufb masks taking channel `c` of 16 packed RGB pixels out of their three 16-byte vectors
// (source vector `v`): output byte i is pixel i's byte 3 i + c, or 0x80 (zero) from another.
struct DeinterleaveMasks {
  alignas(16) unsigned char bytes[3][3][16];
  constexpr DeinterleaveMasks() : bytes{} {
    for (int c = 0; c < 3; ++c)
      for (int v = 0; v < 3; ++v)
        for (int i = 0; i < 16; ++i) {
          const int at = 3 * i + c - 16 * v;
          bytes[c][v][i] = at >= 0 && at < 16 ? static_cast<unsigned char>(at) : 0x80;
        }
  }
};
constexpr DeinterleaveMasks kDeinterleave;

// Grey of 16 pixels: pmaddwd of (R, G) pairs with (kR, kG) plus (B, 1) with (kB, 2^14), the
// same integers as Grey(), then shifted and packed back.
__attribute__((target("avx2"))) void ToGreyAvx2(const Rgb8* color, std::uint8_t* grey,
                                                std::size_t steps) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(color);
  const auto mask = [](int c, int v) {
    return _mm_load_si128(reinterpret_cast<const __m128i*>(kDeinterleave.bytes[c][v]));
  };
  const __m256i rg_weights = _mm256_set1_epi32(kR | (kG << 16));
  const __m256i b1_weights = _mm256_set1_epi32(kB | ((1 << (kShift - 1)) << 16));
  const __m256i ones = _mm256_set1_epi16(1);
  for (std::size_t step = 0; step < steps; ++step) {
    const unsigned char* at = bytes + step * 48;
    const __m128i v[3] = {_mm_loadu_si128(reinterpret_cast<const __m128i*>(at)),
                          _mm_loadu_si128(reinterpret_cast<const __m128i*>(at + 16)),
                          _mm_loadu_si128(reinterpret_cast<const __m128i*>(at + 32))};
    __m128i channel[3];
    for (int c = 0; c < 3; ++c) {
      channel[c] = _mm_or_si128(
          _mm_or_si128(_mm_shuffle_epi8(v[0], mask(c, 0)), _mm_shuffle_epi8(v[1], mask(c, 1))),
          _mm_shuffle_epi8(v[2], mask(c, 2)));
    }
    // 16 pixels in 16-bit lanes; the in-lane unpacks and packs below undo each other.
    const __m256i r = _mm256_cvtepu8_epi16(channel[0]);
    const __m256i g = _mm256_cvtepu8_epi16(channel[1]);
    const __m256i b = _mm256_cvtepu8_epi16(channel[2]);
    const __m256i lo =
        _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpacklo_epi16(r, g), rg_weights),
                         _mm256_madd_epi16(_mm256_unpacklo_epi16(b, ones), b1_weights));
    const __m256i hi =
        _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpackhi_epi16(r, g), rg_weights),
                         _mm256_madd_epi16(_mm256_unpackhi_epi16(b, ones), b1_weights));
    const __m256i grey16 =
        _mm256_packs_epi32(_mm256_srli_epi32(lo, kShift), _mm256_srli_epi32(hi, kShift));
    _mm_storeu_si128(
        reinterpret_cast<__m128i*>(grey + step * 16),
        _mm_packus_epi16(_mm256_castsi256_si128(grey16), _mm256_extracti128_si256(grey16, 1)));
  }
}

// The Laplacian of 8-bit values is an integer in [-1020, 1020]: sums are exact in int64 (and
// OpenCV's double sums of them are exact too), so the order does not matter and only the final
// step of VarianceOfLaplacian can round.
struct LaplacianSums {
  std::int64_t sum = 0, sum2 = 0;
};

void AddLaplacianAt(const ImageView<std::uint8_t>& grey, int row, int up, int down, int col,
                    LaplacianSums& sums) {
  const int w = grey.width;
  const int left = Reflect101(col - 1, w), right = Reflect101(col + 1, w);
  const int lap = grey.at(col, up) + grey.at(col, down) + grey.at(left, row) + grey.at(right, row) -
                  4 * grey.at(col, row);
  sums.sum += lap;
  sums.sum2 += static_cast<std::int64_t>(lap) * lap;
}

// Columns [1, end) of one row, 16 a step (end - 1 a multiple of 16): the Laplacian in 16-bit
// lanes, its sum and square sum by pmaddwd into 32-bit lanes (at most 2 x 2 x 1020^2 a lane a
// step), flushed every 256 steps.
void AddLaplacianRowSse2(const std::uint8_t* up, const std::uint8_t* mid, const std::uint8_t* down,
                         int end, LaplacianSums& sums) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i ones = _mm_set1_epi16(1);
  for (int begin = 1; begin < end; begin += 16 * 256) {
    const int stop = std::min(end, begin + 16 * 256);
    __m128i sum = zero, sum2 = zero;
    for (int col = begin; col < stop; col += 16) {
      const auto load = [](const std::uint8_t* p) {
        return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
      };
      const __m128i u = load(up + col), d = load(down + col), l = load(mid + col - 1);
      const __m128i r = load(mid + col + 1), c = load(mid + col);
      for (int h = 0; h < 2; ++h) {
        const auto widen = [&](__m128i x) {
          return h ? _mm_unpackhi_epi8(x, zero) : _mm_unpacklo_epi8(x, zero);
        };
        const __m128i around =
            _mm_add_epi16(_mm_add_epi16(widen(u), widen(d)), _mm_add_epi16(widen(l), widen(r)));
        const __m128i lap = _mm_sub_epi16(around, _mm_slli_epi16(widen(c), 2));
        sum = _mm_add_epi32(sum, _mm_madd_epi16(lap, ones));
        sum2 = _mm_add_epi32(sum2, _mm_madd_epi16(lap, lap));
      }
    }
    alignas(16) std::int32_t s[4], s2[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(s), sum);
    _mm_store_si128(reinterpret_cast<__m128i*>(s2), sum2);
    for (int j = 0; j < 4; ++j) {
      sums.sum += s[j];
      sums.sum2 += static_cast<std::uint32_t>(s2[j]);
    }
  }
}

[[gnu::always_inline]] __attribute__((target("avx2"))) inline __m256i Widen16(
    const std::uint8_t* p) {
  return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

// The same with AVX2: 16 columns a step widened whole (vpmovzxbw), at most 2 x 1020^2 a
// 32-bit lane a step.
__attribute__((target("avx2"))) void AddLaplacianRowAvx2(const std::uint8_t* up,
                                                         const std::uint8_t* mid,
                                                         const std::uint8_t* down, int end,
                                                         LaplacianSums& sums) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i ones = _mm256_set1_epi16(1);
  for (int begin = 1; begin < end; begin += 16 * 256) {
    const int stop = std::min(end, begin + 16 * 256);
    __m256i sum = zero, sum2 = zero;
    for (int col = begin; col < stop; col += 16) {
      const __m256i around =
          _mm256_add_epi16(_mm256_add_epi16(Widen16(up + col), Widen16(down + col)),
                           _mm256_add_epi16(Widen16(mid + col - 1), Widen16(mid + col + 1)));
      const __m256i lap = _mm256_sub_epi16(around, _mm256_slli_epi16(Widen16(mid + col), 2));
      sum = _mm256_add_epi32(sum, _mm256_madd_epi16(lap, ones));
      sum2 = _mm256_add_epi32(sum2, _mm256_madd_epi16(lap, lap));
    }
    alignas(32) std::int32_t s[8], s2[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(s), sum);
    _mm256_store_si256(reinterpret_cast<__m256i*>(s2), sum2);
    for (int j = 0; j < 8; ++j) {
      sums.sum += s[j];
      sums.sum2 += static_cast<std::uint32_t>(s2[j]);
    }
  }
}

std::atomic<int> simd_cap{-1};

bool UseAvx2() {
  return SimdWidthCappedAt(simd_cap.load(std::memory_order_relaxed)) >= SimdWidth::kAvx2;
}

}  // namespace

namespace variance_of_laplacian_internal {
void LimitSimdForTesting(int level) { simd_cap.store(level); }
}  // namespace variance_of_laplacian_internal

Image<std::uint8_t> ToGrey8(ImageView<Rgb8> color) {
  static_assert(sizeof(Rgb8) == 3, "the kernel reads pixels as packed RGB bytes");
  Image<std::uint8_t> grey(color.width, color.height);
  const std::size_t n = grey.pixels.size();
  std::size_t k = 0;
  if (UseAvx2()) {
    ToGreyAvx2(color.pixels.data(), grey.pixels.data(), n / 16);
    k = n - n % 16;
  }
  for (; k < n; ++k) grey.pixels[k] = Grey(color.pixels[k]);
  return grey;
}

double VarianceOfLaplacian(ImageView<std::uint8_t> grey) {
  const int w = grey.width, h = grey.height;
  if (w <= 0 || h <= 0) return 0.0;
  LaplacianSums sums;
  const bool avx2 = UseAvx2();
  const int vector_end = w >= 18 ? 1 + (w - 2) / 16 * 16 : 1;  // loads reach col + 16 <= w - 1
  for (int row = 0; row < h; ++row) {
    const int up = Reflect101(row - 1, h), down = Reflect101(row + 1, h);
    const std::uint8_t* base = grey.pixels.data();
    if (vector_end > 1) {
      const auto row_kernel = avx2 ? AddLaplacianRowAvx2 : AddLaplacianRowSse2;
      row_kernel(base + std::size_t(up) * w, base + std::size_t(row) * w,
                 base + std::size_t(down) * w, vector_end, sums);
      AddLaplacianAt(grey, row, up, down, 0, sums);
    }
    for (int col = vector_end > 1 ? vector_end : 0; col < w; ++col) {
      AddLaplacianAt(grey, row, up, down, col, sums);
    }
  }
  // cv::meanStdDev: scale = 1/n; mean = s*scale; sd = sqrt(max(sq*scale - mean^2, 0)).
  const double scale = 1.0 / (static_cast<double>(w) * h);
  const double mean = static_cast<double>(sums.sum) * scale;
  const double sd = std::sqrt(std::max(static_cast<double>(sums.sum2) * scale - mean * mean, 0.0));
  return sd * sd;
}

double VarianceOfLaplacianOfColor(ImageView<Rgb8> color) {
  return VarianceOfLaplacian(ToGrey8(color));
}

}  // namespace rio10
