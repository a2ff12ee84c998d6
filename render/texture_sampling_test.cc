#include "render/texture_sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "render/ray_trace.h"

namespace rio10::texture_sampling {
namespace {

// The renderer's colour rule as it was written first (scalar, std::lround): the reference the
// fast path must match byte for byte.
Rgb8 ReferenceBilinearTexel(const ColorImage& texture, float u, float v) {
  const float x = u * static_cast<float>(texture.width) - 0.5f;
  const float y = (1.0f - v) * static_cast<float>(texture.height) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  auto clamp_x = [&](float c) { return std::clamp(static_cast<int>(c), 0, texture.width - 1); };
  auto clamp_y = [&](float c) { return std::clamp(static_cast<int>(c), 0, texture.height - 1); };
  const int x0 = clamp_x(fx), x1 = clamp_x(fx + 1), y0 = clamp_y(fy), y1 = clamp_y(fy + 1);
  const Rgb8 c00 = texture.at(x0, y0), c10 = texture.at(x1, y0);
  const Rgb8 c01 = texture.at(x0, y1), c11 = texture.at(x1, y1);
  auto mix = [&](std::uint8_t a, std::uint8_t b, std::uint8_t c, std::uint8_t d) {
    const float top = a + (b - a) * ax;
    const float bottom = c + (d - c) * ax;
    return static_cast<std::uint8_t>(std::clamp(std::lround(top + (bottom - top) * ay), 0L, 255L));
  };
  return {mix(c00.r, c10.r, c01.r, c11.r), mix(c00.g, c10.g, c01.g, c11.g),
          mix(c00.b, c10.b, c01.b, c11.b)};
}

std::uint8_t ReferenceRoundToByte(float x) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(x), 0L, 255L));
}

std::uint16_t ReferenceDepthMm(float z_m) {
  const float mm = std::round(z_m * 1000.0f);
  if (!(mm >= 1.0f) || mm > 65535.0f) return 0;
  return static_cast<std::uint16_t>(mm);
}

TEST(TextureSampling, RoundToByteIsLroundClampedOnHalvesAndNeighbours) {
  for (int i = -600; i <= 600; ++i) {
    const float half = 0.5f * static_cast<float>(i);  // every half and whole from -300 to 300
    for (const float x : {half, std::nextafter(half, -1e9f), std::nextafter(half, 1e9f)}) {
      ASSERT_EQ(RoundToByte(x), ReferenceRoundToByte(x)) << x;
      alignas(16) std::int32_t lanes[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(lanes), RoundToBytes(_mm_set1_ps(x)));
      ASSERT_EQ(lanes[0], ReferenceRoundToByte(x)) << x;
    }
  }
  EXPECT_EQ(RoundToByte(std::nanf("")), 0);
  EXPECT_EQ(RoundToByte(1e30f), 255);
  EXPECT_EQ(RoundToByte(-1e30f), 0);
}

TEST(TextureSampling, RoundToByteMatchesOnRandomFloats) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> value(-2.0f, 258.0f);
  for (int i = 0; i < 1000000; ++i) {
    const float x = value(rng);
    ASSERT_EQ(RoundToByte(x), ReferenceRoundToByte(x)) << x;
  }
}

TEST(TextureSampling, DepthMmMatchesRoundToNearestOnHalfMillimetres) {
  for (int i = 0; i <= 2 * 65540; ++i) {
    const float mm = 0.5f * static_cast<float>(i);
    for (const float m : {mm, std::nextafter(mm, 0.0f), std::nextafter(mm, 1e9f)}) {
      const float z_m = m / 1000.0f;
      ASSERT_EQ(ray_trace::DepthMm(z_m), ReferenceDepthMm(z_m)) << z_m;
    }
  }
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> depth_m(-1.0f, 70.0f);
  for (int i = 0; i < 1000000; ++i) {
    const float z_m = depth_m(rng);
    ASSERT_EQ(ray_trace::DepthMm(z_m), ReferenceDepthMm(z_m)) << z_m;
  }
  EXPECT_EQ(ray_trace::DepthMm(std::nanf("")), 0);
}

TEST(TextureSampling, BilinearTexelMatchesTheScalarRuleByteForByte) {
  std::mt19937 rng(3);
  for (const auto& [w, h] : {std::pair{1, 1}, {2, 3}, {37, 19}, {256, 128}}) {
    ColorImage texture(w, h);
    std::uniform_int_distribution<int> byte(0, 255);
    for (Rgb8& c : texture.pixels) {
      c = {static_cast<std::uint8_t>(byte(rng)), static_cast<std::uint8_t>(byte(rng)),
           static_cast<std::uint8_t>(byte(rng))};
    }
    const PackedTexture packed = PackTexture(texture);
    // Beyond [0, 1] too (clamped at the edges), and texel centres and edges exactly.
    std::uniform_real_distribution<float> coordinate(-0.25f, 1.25f);
    for (int i = 0; i < 200000; ++i) {
      float u = coordinate(rng), v = coordinate(rng);
      if (i % 4 == 1) u = (static_cast<float>(i % (2 * w + 1)) * 0.5f) / static_cast<float>(w);
      if (i % 4 == 2) v = (static_cast<float>(i % (2 * h + 1)) * 0.5f) / static_cast<float>(h);
      const Rgb8 fast = BilinearTexel(packed, u, v),
                 reference = ReferenceBilinearTexel(texture, u, v);
      ASSERT_TRUE(fast == reference) << w << "x" << h << " at " << u << ", " << v;
    }
  }
}

}  // namespace
}  // namespace rio10::texture_sampling
