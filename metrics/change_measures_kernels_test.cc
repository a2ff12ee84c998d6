// The SIMD kernels of metrics/change_measures.cc against the scalar code they replaced (kept
// here as the reference, verbatim but for names): the same doubles, bit for bit, on random
// images of odd sizes, saturated and all-zero images, all-invalid and one-pixel maps.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "metrics/change_measures.h"

namespace rio10 {
namespace {

// ---- the previous scalar code (metrics/change_measures.cc before the SSE2 kernels) ----

struct RefMoments {
  std::array<std::int64_t, 3> sum_i{}, sum_t{}, sum2_i{}, sum2_t{}, cross{};
};

RefMoments RefComputeMoments(ImageView<Rgb8> image, ImageView<Rgb8> templ) {
  constexpr std::size_t kBlockPx = 32768;
  RefMoments m;
  const std::size_t n = image.pixels.size();
  for (std::size_t begin = 0; begin < n; begin += kBlockPx) {
    const std::size_t end = std::min(n, begin + kBlockPx);
    std::uint32_t sum_i[3] = {}, sum_t[3] = {}, sum2_i[3] = {}, sum2_t[3] = {}, cross[3] = {};
    for (std::size_t k = begin; k < end; ++k) {
      const Rgb8 a = image.pixels[k];
      const Rgb8 b = templ.pixels[k];
      const std::uint32_t ca[3] = {a.r, a.g, a.b};
      const std::uint32_t cb[3] = {b.r, b.g, b.b};
      for (int c = 0; c < 3; ++c) {
        sum_i[c] += ca[c];
        sum_t[c] += cb[c];
        sum2_i[c] += ca[c] * ca[c];
        sum2_t[c] += cb[c] * cb[c];
        cross[c] += ca[c] * cb[c];
      }
    }
    for (int c = 0; c < 3; ++c) {
      m.sum_i[c] += sum_i[c];
      m.sum_t[c] += sum_t[c];
      m.sum2_i[c] += sum2_i[c];
      m.sum2_t[c] += sum2_t[c];
      m.cross[c] += cross[c];
    }
  }
  return m;
}

double RefNormalise(double num, double diff2, double wnd_sum2, double templ_norm, bool sqdiff) {
  const double t =
      diff2 <= std::min(0.5, 10 * FLT_EPSILON * wnd_sum2) ? 0.0 : std::sqrt(diff2) * templ_norm;
  if (std::fabs(num) < t) return num / t;
  if (std::fabs(num) < t * 1.125) return num > 0 ? 1.0 : -1.0;
  return sqdiff ? 1.0 : 0.0;
}

double RefNssd(const RefMoments& m) {
  std::int64_t s2i = 0, s2t = 0, cross = 0;
  for (int c = 0; c < 3; ++c) {
    s2i += m.sum2_i[c];
    s2t += m.sum2_t[c];
    cross += m.cross[c];
  }
  const double num = static_cast<double>(s2i + s2t - 2 * cross);
  const double value = RefNormalise(num, static_cast<double>(s2i), static_cast<double>(s2i),
                                    std::sqrt(static_cast<double>(s2t)), true);
  return std::clamp(value, 0.0, 1.0);
}

double RefNccoeff(const RefMoments& m, std::size_t pixels) {
  const double n = static_cast<double>(pixels);
  if (n == 0) return 1.0;
  __int128 num_n = 0, var_i_n = 0, var_t_n = 0;
  std::int64_t s2i = 0;
  for (int c = 0; c < 3; ++c) {
    num_n += static_cast<__int128>(m.cross[c]) * static_cast<__int128>(pixels) -
             static_cast<__int128>(m.sum_i[c]) * m.sum_t[c];
    var_i_n += static_cast<__int128>(m.sum2_i[c]) * static_cast<__int128>(pixels) -
               static_cast<__int128>(m.sum_i[c]) * m.sum_i[c];
    var_t_n += static_cast<__int128>(m.sum2_t[c]) * static_cast<__int128>(pixels) -
               static_cast<__int128>(m.sum_t[c]) * m.sum_t[c];
    s2i += m.sum2_i[c];
  }
  const double templ_var = static_cast<double>(var_t_n) / n;
  if (templ_var / n < DBL_EPSILON) return 1.0;
  const double num = static_cast<double>(num_n) / n;
  const double diff2 = std::max(static_cast<double>(var_i_n) / n, 0.0);
  return RefNormalise(num, diff2, static_cast<double>(s2i), std::sqrt(templ_var), false);
}

double RefSemanticChange(ImageView<std::uint16_t> instance_ids, ImageView<std::uint16_t> ref_ids) {
  std::int64_t both = 0, differ = 0;
  for (std::size_t k = 0; k < instance_ids.pixels.size(); ++k) {
    const std::uint16_t a = instance_ids.pixels[k];
    const std::uint16_t b = ref_ids.pixels[k];
    if (a == 0 || b == 0) continue;
    ++both;
    differ += a != b;
  }
  return both == 0 ? std::numeric_limits<double>::quiet_NaN()
                   : static_cast<double>(differ) / static_cast<double>(both);
}

double RefGeometricChangeMm(DepthView depth_mm, DepthView ref_depth_mm) {
  std::int64_t both = 0, sum_abs_mm = 0;
  for (std::size_t k = 0; k < depth_mm.pixels.size(); ++k) {
    const int a = depth_mm.pixels[k];
    const int b = ref_depth_mm.pixels[k];
    if (a == 0 || b == 0) continue;
    ++both;
    sum_abs_mm += std::abs(a - b);
  }
  return both == 0 ? std::numeric_limits<double>::quiet_NaN()
                   : static_cast<double>(sum_abs_mm) / static_cast<double>(both);
}

// ---- the comparisons ----

// Bit-for-bit equality of two doubles (NaN equal to NaN).
void ExpectSameBits(double got, double expected, const std::string& what) {
  std::uint64_t a = 0, b = 0;
  std::memcpy(&a, &got, 8);
  std::memcpy(&b, &expected, 8);
  EXPECT_EQ(a, b) << what << ": " << got << " vs " << expected;
}

// Sizes: empty, one pixel, odd widths around the 16- and 8-pixel steps, a flush boundary
// (128 x 16 pixels) and the dataset's 540 x 960.
const std::vector<std::pair<int, int>> kSizes = {{0, 0},    {1, 1},    {1, 7},    {7, 3},
                                                 {15, 1},   {17, 1},   {33, 5},   {97, 61},
                                                 {2048, 1}, {2049, 3}, {540, 960}};

enum class Fill { kRandom, kSaturated, kZero, kSparse };

template <typename T>
Image<T> Filled(int w, int h, Fill fill, int max, std::mt19937& rng) {
  Image<T> image(w, h);
  std::uniform_int_distribution<int> value(0, max), coin(0, 9);
  for (T& p : image.pixels) {
    const auto v = [&]() -> int {
      switch (fill) {
        case Fill::kRandom:
          return value(rng);
        case Fill::kSaturated:
          return max;
        case Fill::kZero:
          return 0;
        case Fill::kSparse:
          return coin(rng) < 3 ? 0 : coin(rng) < 5 ? max : value(rng) % 4;
      }
      return 0;
    };
    if constexpr (std::is_same_v<T, Rgb8>) {
      p = {static_cast<std::uint8_t>(v()), static_cast<std::uint8_t>(v()),
           static_cast<std::uint8_t>(v())};
    } else {
      p = static_cast<T>(v());
    }
  }
  return image;
}

TEST(ChangeMeasureKernels, NssdAndNccoeffEqualThePreviousScalarCodeBitForBit) {
  for (const int simd : {0, 1}) {  // SSE2, then AVX2 where the CPU has it
    SCOPED_TRACE(simd ? "AVX2" : "SSE2");
    change_measures_internal::LimitSimdForTesting(simd);
    std::mt19937 rng(5);
    int compared = 0;
    for (const auto& [w, h] : kSizes) {
      for (const Fill fa : {Fill::kRandom, Fill::kSaturated, Fill::kZero, Fill::kSparse}) {
        for (const Fill fb : {Fill::kRandom, Fill::kSaturated, Fill::kZero}) {
          const ColorImage a = Filled<Rgb8>(w, h, fa, 255, rng);
          const ColorImage b = Filled<Rgb8>(w, h, fb, 255, rng);
          const std::string what = std::to_string(w) + "x" + std::to_string(h) + " fills " +
                                   std::to_string(int(fa)) + "," + std::to_string(int(fb));
          const RefMoments m = RefComputeMoments(a, b);
          const ColorChange both = NssdAndNccoeff(a, b);
          ExpectSameBits(both.nssd, RefNssd(m), what + " nssd");
          ExpectSameBits(both.nccoeff, RefNccoeff(m, a.pixels.size()), what + " nccoeff");
          ExpectSameBits(Nssd(a, b), RefNssd(m), what + " Nssd");
          ExpectSameBits(Nccoeff(a, b), RefNccoeff(m, a.pixels.size()), what + " Nccoeff");
          ++compared;
        }
      }
    }
    EXPECT_EQ(compared, 11 * 12);
  }
  change_measures_internal::LimitSimdForTesting(-1);
}

// A near-identical pair (one channel of one pixel off by one, at every position of a 16-pixel
// step and in the scalar tail): the kernel must see every byte in its own channel.
TEST(ChangeMeasureKernels, EveryByteCountsInItsChannel) {
  for (const int simd : {0, 1}) {  // SSE2, then AVX2 where the CPU has it
    SCOPED_TRACE(simd ? "AVX2" : "SSE2");
    change_measures_internal::LimitSimdForTesting(simd);
    std::mt19937 rng(8);
    const ColorImage a = Filled<Rgb8>(37, 3, Fill::kRandom, 254, rng);
    for (std::size_t k = 0; k < a.pixels.size(); ++k) {
      for (int c = 0; c < 3; ++c) {
        ColorImage b = a;
        std::uint8_t* byte = c == 0 ? &b.pixels[k].r : c == 1 ? &b.pixels[k].g : &b.pixels[k].b;
        *byte = static_cast<std::uint8_t>(*byte + 1);
        const RefMoments m = RefComputeMoments(a, b);
        const ColorChange both = NssdAndNccoeff(a, b);
        const std::string what = "pixel " + std::to_string(k) + " channel " + std::to_string(c);
        ExpectSameBits(both.nssd, RefNssd(m), what);
        ExpectSameBits(both.nccoeff, RefNccoeff(m, a.pixels.size()), what);
      }
    }
  }
  change_measures_internal::LimitSimdForTesting(-1);
}

TEST(ChangeMeasureKernels, SemanticAndGeometricChangeEqualThePreviousScalarCodeBitForBit) {
  for (const int simd : {0, 1}) {  // SSE2, then AVX2 where the CPU has it
    SCOPED_TRACE(simd ? "AVX2" : "SSE2");
    change_measures_internal::LimitSimdForTesting(simd);
    std::mt19937 rng(6);
    int compared = 0;
    for (const auto& [w, h] : kSizes) {
      for (const Fill fa : {Fill::kRandom, Fill::kSaturated, Fill::kZero, Fill::kSparse}) {
        for (const Fill fb : {Fill::kRandom, Fill::kZero, Fill::kSparse}) {
          const std::string what = std::to_string(w) + "x" + std::to_string(h) + " fills " +
                                   std::to_string(int(fa)) + "," + std::to_string(int(fb));
          // Ids from a small range (many equal), depths over the whole 16 bits.
          const InstanceImage ia = Filled<std::uint16_t>(w, h, fa, 5, rng);
          const InstanceImage ib = Filled<std::uint16_t>(w, h, fb, 5, rng);
          ExpectSameBits(SemanticChange(ia, ib), RefSemanticChange(ia, ib), what + " semantic");
          const DepthImage da = Filled<std::uint16_t>(w, h, fa, 65535, rng);
          const DepthImage db = Filled<std::uint16_t>(w, h, fb, 65535, rng);
          ExpectSameBits(GeometricChangeMm(da, db), RefGeometricChangeMm(da, db),
                         what + " geometric");
          ++compared;
        }
      }
    }
    EXPECT_EQ(compared, 11 * 12);
  }
  change_measures_internal::LimitSimdForTesting(-1);
}

// The largest differences at every pixel for longer than one flush of the lane counters.
TEST(ChangeMeasureKernels, CountersDoNotOverflowOnExtremeImages) {
  for (const int simd : {0, 1}) {  // SSE2, then AVX2 where the CPU has it
    SCOPED_TRACE(simd ? "AVX2" : "SSE2");
    change_measures_internal::LimitSimdForTesting(simd);
    DepthImage near(1024, 300, 1), far(1024, 300, 65535);
    ExpectSameBits(GeometricChangeMm(near, far), 65534.0, "geometric");
    InstanceImage a(1024, 300, 1), b(1024, 300, 2);
    ExpectSameBits(SemanticChange(a, b), 1.0, "semantic");
    const ColorImage white(1024, 300, Rgb8{255, 255, 255}), black(1024, 300, Rgb8{0, 0, 1});
    const RefMoments m = RefComputeMoments(white, black);
    ExpectSameBits(NssdAndNccoeff(white, black).nssd, RefNssd(m), "nssd");
    ExpectSameBits(NssdAndNccoeff(white, white).nssd, RefNssd(RefComputeMoments(white, white)),
                   "nssd same");
  }
  change_measures_internal::LimitSimdForTesting(-1);
}

}  // namespace
}  // namespace rio10
