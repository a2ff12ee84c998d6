// What a ray hit's colour is made of (render/render_scene.h): bilinear texture lookups and the
// rounding of an interpolated channel to a byte. The texture is held with one 32-bit word per
// texel and the three channels are mixed in one SSE2 vector, rounded inline. Each channel gets
// exactly the float operations of the scalar rule (reference: the test), so the bytes are the
// same. This is the scalar shading; render/lane_shading.h does the same per SIMD lane.
#pragma once

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "metrics/base/image.h"

namespace rio10::texture_sampling {

// std::clamp(std::lround(x), 0, 255) for any non-NaN x (halves away from zero; NaN gives 0),
// without a call: the fraction x - trunc(x) of a float in [0, 255) is exact.
inline std::uint8_t RoundToByte(float x) {
  if (!(x > 0.0f)) return 0;  // lround of (-0.5, 0] is 0, below that negative: clamped to 0
  if (x >= 255.0f) return 255;
  const int whole = static_cast<int>(x);
  return static_cast<std::uint8_t>(whole + (x - static_cast<float>(whole) >= 0.5f ? 1 : 0));
}

// RoundToByte on four lanes at once (as 32-bit integers).
inline __m128i RoundToBytes(__m128 x) {
  const __m128 positive = _mm_cmpgt_ps(x, _mm_setzero_ps());
  const __m128 saturated = _mm_cmpge_ps(x, _mm_set1_ps(255.0f));
  const __m128i whole = _mm_cvttps_epi32(x);
  const __m128 fraction = _mm_sub_ps(x, _mm_cvtepi32_ps(whole));
  const __m128i up = _mm_castps_si128(_mm_cmpge_ps(fraction, _mm_set1_ps(0.5f)));
  __m128i rounded = _mm_sub_epi32(whole, up);  // up is -1 where the fraction rounds up
  rounded = _mm_or_si128(_mm_andnot_si128(_mm_castps_si128(saturated), rounded),
                         _mm_and_si128(_mm_castps_si128(saturated), _mm_set1_epi32(255)));
  return _mm_and_si128(rounded, _mm_castps_si128(positive));
}

// A texture as one word per texel, r | g << 8 | b << 16 (what BilinearTexel reads).
struct PackedTexture {
  int width = 0, height = 0;
  std::vector<std::uint32_t> texels;  // row-major, same layout as the ColorImage
};

inline PackedTexture PackTexture(const ColorImage& texture) {
  PackedTexture packed{texture.width, texture.height, {}};
  packed.texels.reserve(texture.pixels.size());
  for (const Rgb8& c : texture.pixels) {
    packed.texels.push_back(c.r | static_cast<std::uint32_t>(c.g) << 8 |
                            static_cast<std::uint32_t>(c.b) << 16);
  }
  return packed;
}

inline __m128 TexelChannels(std::uint32_t texel) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i bytes = _mm_cvtsi32_si128(static_cast<int>(texel));
  return _mm_cvtepi32_ps(_mm_unpacklo_epi16(_mm_unpacklo_epi8(bytes, zero), zero));
}

// Bilinear texel at OBJ texture coordinates (u right, v up); texel centres at (i + 0.5) / size;
// clamped to the edge. Per channel: top = c00 + (c10 - c00) ax, bottom = c01 + (c11 - c01) ax,
// RoundToByte(top + (bottom - top) ay).
inline Rgb8 BilinearTexel(const PackedTexture& texture, float u, float v) {
  const float x = u * static_cast<float>(texture.width) - 0.5f;
  const float y = (1.0f - v) * static_cast<float>(texture.height) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  auto clamp_x = [&](float c) { return std::clamp(static_cast<int>(c), 0, texture.width - 1); };
  auto clamp_y = [&](float c) { return std::clamp(static_cast<int>(c), 0, texture.height - 1); };
  const int x0 = clamp_x(fx), x1 = clamp_x(fx + 1), y0 = clamp_y(fy), y1 = clamp_y(fy + 1);
  const std::uint32_t* row0 = &texture.texels[static_cast<std::size_t>(y0) * texture.width];
  const std::uint32_t* row1 = &texture.texels[static_cast<std::size_t>(y1) * texture.width];
  const __m128 c00 = TexelChannels(row0[x0]), c10 = TexelChannels(row0[x1]);
  const __m128 c01 = TexelChannels(row1[x0]), c11 = TexelChannels(row1[x1]);
  const __m128 wx = _mm_set1_ps(ax), wy = _mm_set1_ps(ay);
  // The channel differences are small integers, exact in float as in int.
  const __m128 top = _mm_add_ps(c00, _mm_mul_ps(_mm_sub_ps(c10, c00), wx));
  const __m128 bottom = _mm_add_ps(c01, _mm_mul_ps(_mm_sub_ps(c11, c01), wx));
  const __m128 mixed = _mm_add_ps(top, _mm_mul_ps(_mm_sub_ps(bottom, top), wy));
  const __m128i bytes = RoundToBytes(mixed);
  const std::uint32_t rgb = static_cast<std::uint32_t>(
      _mm_cvtsi128_si32(_mm_packus_epi16(_mm_packs_epi32(bytes, bytes), bytes)));
  return {static_cast<std::uint8_t>(rgb), static_cast<std::uint8_t>(rgb >> 8),
          static_cast<std::uint8_t>(rgb >> 16)};
}

}  // namespace rio10::texture_sampling
