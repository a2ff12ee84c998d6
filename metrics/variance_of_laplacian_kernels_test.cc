// The SIMD kernels of metrics/variance_of_laplacian.cc (AVX2 grey conversion, SSE2 Laplacian
// rows) against the scalar code they replaced, kept here as the reference: the same grey bytes
// and the same doubles, bit for bit, on random, flat and extreme images of every small width
// (the vector steps, the mirrored borders, the scalar tails) and the dataset's size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "metrics/variance_of_laplacian.h"

namespace rio10 {
namespace {

// ---- the previous scalar code ----

int RefReflect101(int index, int length) {
  if (length == 1) return 0;
  if (index < 0) return -index;
  if (index >= length) return 2 * length - 2 - index;
  return index;
}

Image<std::uint8_t> RefToGrey8(ImageView<Rgb8> color) {
  Image<std::uint8_t> grey(color.width, color.height);
  constexpr int kR = 9798, kG = 19235, kB = 3735, kShift = 15;
  for (std::size_t k = 0; k < grey.pixels.size(); ++k) {
    const Rgb8 p = color.pixels[k];
    grey.pixels[k] =
        static_cast<std::uint8_t>((p.r * kR + p.g * kG + p.b * kB + (1 << (kShift - 1))) >> kShift);
  }
  return grey;
}

double RefVarianceOfLaplacian(ImageView<std::uint8_t> grey) {
  const int w = grey.width, h = grey.height;
  if (w <= 0 || h <= 0) return 0.0;
  std::int64_t sum = 0, sum2 = 0;
  for (int row = 0; row < h; ++row) {
    const int up = RefReflect101(row - 1, h), down = RefReflect101(row + 1, h);
    for (int col = 0; col < w; ++col) {
      const int left = RefReflect101(col - 1, w), right = RefReflect101(col + 1, w);
      const int lap = grey.at(col, up) + grey.at(col, down) + grey.at(left, row) +
                      grey.at(right, row) - 4 * grey.at(col, row);
      sum += lap;
      sum2 += static_cast<std::int64_t>(lap) * lap;
    }
  }
  const double scale = 1.0 / (static_cast<double>(w) * h);
  const double mean = static_cast<double>(sum) * scale;
  const double sd = std::sqrt(std::max(static_cast<double>(sum2) * scale - mean * mean, 0.0));
  return sd * sd;
}

// ---- the comparisons ----

void ExpectSameBits(double got, double expected, const std::string& what) {
  std::uint64_t a = 0, b = 0;
  std::memcpy(&a, &got, 8);
  std::memcpy(&b, &expected, 8);
  EXPECT_EQ(a, b) << what << ": " << got << " vs " << expected;
}

enum class Fill { kRandom, kFlat, kChecker, kExtreme };

ColorImage Filled(int w, int h, Fill fill, std::mt19937& rng) {
  ColorImage image(w, h);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const auto b = [&] { return static_cast<std::uint8_t>(byte(rng)); };
      const std::uint8_t on = (r + c) % 2 ? 255 : 0;
      switch (fill) {
        case Fill::kRandom:
          image.at(c, r) = {b(), b(), b()};
          break;
        case Fill::kFlat:
          image.at(c, r) = {77, 77, 77};
          break;
        case Fill::kChecker:  // the largest Laplacian everywhere: +-1020
          image.at(c, r) = {on, on, on};
          break;
        case Fill::kExtreme:
          image.at(c, r) = byte(rng) % 2 ? Rgb8{255, 255, 255} : Rgb8{0, 0, 0};
          break;
      }
    }
  }
  return image;
}

TEST(VarianceOfLaplacianKernels, GreyAndVolEqualThePreviousScalarCodeBitForBit) {
  for (const int simd : {0, 1}) {  // scalar grey and SSE2, then AVX2 where the CPU has it
    SCOPED_TRACE(simd ? "AVX2" : "SSE2");
    variance_of_laplacian_internal::LimitSimdForTesting(simd);
    std::mt19937 rng(12);
    std::vector<std::pair<int, int>> sizes = {{0, 0}, {0, 5}, {5, 0}, {540, 960}, {4099, 3}};
    for (int w = 1; w <= 70; ++w) sizes.push_back({w, 1 + w % 4});
    for (const auto& [w, h] : sizes) {
      for (const Fill fill : {Fill::kRandom, Fill::kFlat, Fill::kChecker, Fill::kExtreme}) {
        const ColorImage color = Filled(w, h, fill, rng);
        const std::string what =
            std::to_string(w) + "x" + std::to_string(h) + " fill " + std::to_string(int(fill));
        const Image<std::uint8_t> grey = ToGrey8(color);
        const Image<std::uint8_t> ref = RefToGrey8(color);
        ASSERT_TRUE(grey.pixels == ref.pixels) << what;
        ExpectSameBits(VarianceOfLaplacian(grey), RefVarianceOfLaplacian(ref), what);
        ExpectSameBits(VarianceOfLaplacianOfColor(color), RefVarianceOfLaplacian(ref), what);
      }
    }
  }
  variance_of_laplacian_internal::LimitSimdForTesting(-1);
}

// Every colour of a 2^24 cube's 64 x 64 x 64 lattice and its neighbours, through the grey
// kernel at every position of its 16-pixel step.
TEST(VarianceOfLaplacianKernels, GreyConversionEqualsTheScalarFormulaOnManyColours) {
  for (const int simd : {0, 1}) {  // scalar grey and SSE2, then AVX2 where the CPU has it
    SCOPED_TRACE(simd ? "AVX2" : "SSE2");
    variance_of_laplacian_internal::LimitSimdForTesting(simd);
    ColorImage color(4 * 64 * 64 + 5, 64);
    std::size_t k = 0;
    for (int r = 0; r < 256; r += 4)
      for (int g = 0; g < 256; g += 4)
        for (int b = 0; b < 256; ++b)
          if (k < color.pixels.size()) {
            color.pixels[k++] = {static_cast<std::uint8_t>(r + b % 4),
                                 static_cast<std::uint8_t>(g + (b / 4) % 4),
                                 static_cast<std::uint8_t>(b)};
          }
    EXPECT_TRUE(ToGrey8(color).pixels == RefToGrey8(color).pixels);
  }
  variance_of_laplacian_internal::LimitSimdForTesting(-1);
}

}  // namespace
}  // namespace rio10
