// Internal to render/lane_shading.cc and render/lane_shading_avx512.cc: what the 8-lane (AVX2)
// and 16-lane (AVX-512) paths share: setting up a packet row's rays, writing a row of pixels and
// the shuffle that takes a byte channel of packed colours.
#pragma once

#include <immintrin.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "render/lane_shading.h"

// Only functions marked so use AVX2 / AVX-512 (the rest of the binary stays baseline x86-64);
// "fma" is never enabled and the files build with -ffp-contract=off, so no multiply-add is fused
// and the lanes round as the scalar code.
#define RIO10_AVX2 __attribute__((target("avx2")))
#define RIO10_AVX512 __attribute__((target("avx2,avx512f,avx512bw,avx512dq,avx512vl")))

namespace rio10::lane_shading::rows {

using ray_trace::PixelRect;
using ray_trace::RayCamera;

// The byte shuffle that takes one byte channel of r | g << 8 | b << 16 words, byte kShift / 8 of
// each 32-bit word moved down and the other three zero: 64-bit word `half` (0 or 1) of each
// 128-bit lane's pattern (a constant, so that either width folds it into one).
constexpr std::uint64_t ChannelPickWord(int shift, int half) {
  const std::uint64_t first = static_cast<std::uint64_t>(shift / 8 + 8 * half);
  return 0xFFFFFF00FFFFFF00u | first | (first + 4) << 32;
}

RIO10_AVX2 inline __m128i PackU16(__m256i x) {
  return _mm_packus_epi32(_mm256_castsi256_si128(x), _mm256_extracti128_si256(x, 1));
}

// Zeros pixels [p, p + count) of every target (a packet row without a shaded hit).
inline void ClearRow(std::size_t p, int count, const ShadeTarget& target) {
  if (target.depth_mm != nullptr) std::fill_n(target.depth_mm + p, count, std::uint16_t{0});
  if (target.color != nullptr) std::fill_n(target.color + p, count, Rgb8{});
  if (target.instance_ids != nullptr) std::fill_n(target.instance_ids + p, count, std::uint16_t{0});
  if (target.class_ids != nullptr) std::fill_n(target.class_ids + p, count, std::uint16_t{0});
}

// Writes pixels [p, p + count) (count <= 8) of every target from eight lanes of 32-bit values.
RIO10_AVX2 inline void StoreRow(std::size_t p, int count, __m256i depth, __m256i rgb,
                                __m256i instance, __m256i klass, const ShadeTarget& target) {
  if (count == 8) {
    if (target.depth_mm != nullptr) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(target.depth_mm + p), PackU16(depth));
    }
    if (target.color != nullptr) {
      // 3 bytes per pixel: 12 per 128-bit half, then the halves' dwords moved together.
      const __m256i shuffle =
          _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1, 0, 1, 2, 4, 5, 6,
                           8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
      const __m256i bytes = _mm256_permutevar8x32_epi32(_mm256_shuffle_epi8(rgb, shuffle),
                                                        _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 7, 7));
      auto* out = reinterpret_cast<unsigned char*>(target.color + p);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm256_castsi256_si128(bytes));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + 16), _mm256_extracti128_si256(bytes, 1));
    }
    if (target.instance_ids != nullptr) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(target.instance_ids + p), PackU16(instance));
    }
    if (target.class_ids != nullptr) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(target.class_ids + p), PackU16(klass));
    }
    return;
  }
  alignas(32) std::uint32_t lanes[4][8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes[0]), depth);
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes[1]), rgb);
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes[2]), instance);
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes[3]), klass);
  for (int i = 0; i < count; ++i) {
    if (target.depth_mm != nullptr)
      target.depth_mm[p + i] = static_cast<std::uint16_t>(lanes[0][i]);
    if (target.color != nullptr) {
      const std::uint32_t c = lanes[1][i];
      target.color[p + i] = {static_cast<std::uint8_t>(c), static_cast<std::uint8_t>(c >> 8),
                             static_cast<std::uint8_t>(c >> 16)};
    }
    if (target.instance_ids != nullptr) {
      target.instance_ids[p + i] = static_cast<std::uint16_t>(lanes[2][i]);
    }
    if (target.class_ids != nullptr) {
      target.class_ids[p + i] = static_cast<std::uint16_t>(lanes[3][i]);
    }
  }
}

// Rays of pixels (col0 .. col0 + 7, row) into lanes [o, o + 8) of a packet, as
// ray_trace::TraceTilePackets sets them up; `inside` is all ones for the columns inside the tile.
template <typename RayHit>
RIO10_AVX2 inline void SetUpRow(const RayCamera& cam, int col0, int row, __m256i inside, int o,
                                RayHit& rh, int* valid) {
  const __m256 fc = _mm256_cvtepi32_ps(
      _mm256_add_epi32(_mm256_set1_epi32(col0), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
  const __m256 fr = _mm256_set1_ps(static_cast<float>(row));
  const __m256 invalid_id =
      _mm256_castsi256_ps(_mm256_set1_epi32(static_cast<int>(RTC_INVALID_GEOMETRY_ID)));
  _mm256_store_si256(reinterpret_cast<__m256i*>(&valid[o]), inside);
  _mm256_store_ps(&rh.ray.org_x[o], _mm256_set1_ps(cam.org[0]));
  _mm256_store_ps(&rh.ray.org_y[o], _mm256_set1_ps(cam.org[1]));
  _mm256_store_ps(&rh.ray.org_z[o], _mm256_set1_ps(cam.org[2]));
  // (col * dir_col + row * dir_row) + dir_base
  auto dir = [&](int k) RIO10_AVX2 {
    return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(fc, _mm256_set1_ps(cam.dir_col[k])),
                                       _mm256_mul_ps(fr, _mm256_set1_ps(cam.dir_row[k]))),
                         _mm256_set1_ps(cam.dir_base[k]));
  };
  _mm256_store_ps(&rh.ray.dir_x[o], dir(0));
  _mm256_store_ps(&rh.ray.dir_y[o], dir(1));
  _mm256_store_ps(&rh.ray.dir_z[o], dir(2));
  _mm256_store_ps(&rh.ray.tnear[o], _mm256_set1_ps(cam.near_m));
  _mm256_store_ps(&rh.ray.tfar[o], _mm256_set1_ps(cam.far_m));
  _mm256_store_ps(&rh.ray.time[o], _mm256_setzero_ps());
  _mm256_store_si256(reinterpret_cast<__m256i*>(&rh.ray.mask[o]), _mm256_set1_epi32(-1));
  _mm256_store_si256(reinterpret_cast<__m256i*>(&rh.ray.id[o]), _mm256_setzero_si256());
  _mm256_store_si256(reinterpret_cast<__m256i*>(&rh.ray.flags[o]), _mm256_setzero_si256());
  _mm256_store_ps(reinterpret_cast<float*>(&rh.hit.geomID[o]), invalid_id);
  _mm256_store_ps(reinterpret_cast<float*>(&rh.hit.primID[o]), invalid_id);
  _mm256_store_ps(reinterpret_cast<float*>(&rh.hit.instID[0][o]), invalid_id);
}

RIO10_AVX2 inline __m256i ColumnsInside(int col0, int col1) {
  const __m256i cols =
      _mm256_add_epi32(_mm256_set1_epi32(col0), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(col1), cols);
}

// 16-ray packets shaded in 16 AVX-512 lanes (render/lane_shading_avx512.cc); needs AVX-512
// F, BW, DQ and VL.
void TraceTileAvx512(RTCScene scene, RTCIntersectContext& context, const RayCamera& cam,
                     const PixelRect& tile, const ShadeSource& source, const ShadeTarget& target);

}  // namespace rio10::lane_shading::rows
