// The 16-lane (AVX-512) shading of render/lane_shading.h: a whole 16-ray packet (two rows of 8
// pixels) at once. The same float operations per lane as the 8-lane path and the scalar code.
// GCC 12's AVX-512 intrinsics start from _mm512_undefined_*() and trip -Wmaybe-uninitialized.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "render/lane_rows.h"
#include "render/lane_shading.h"

namespace rio10::lane_shading::rows {
namespace {

RIO10_AVX512 inline __m512 Set(float x) { return _mm512_set1_ps(x); }
RIO10_AVX512 inline __m512i Set(int x) { return _mm512_set1_epi32(x); }

// texture_sampling::RoundToByte on 16 lanes, as 32-bit integers.
RIO10_AVX512 inline __m512i RoundToBytes(__m512 x) {
  // max(x, 0) is 0 for NaN (the second operand) and for x <= 0, as the scalar rule gives.
  const __m512 clamped = _mm512_min_ps(_mm512_max_ps(x, _mm512_setzero_ps()), Set(255.0f));
  const __m512i whole = _mm512_cvttps_epi32(clamped);
  const __m512 fraction = _mm512_sub_ps(clamped, _mm512_cvtepi32_ps(whole));
  const __mmask16 up = _mm512_cmp_ps_mask(fraction, Set(0.5f), _CMP_GE_OQ);
  return _mm512_mask_add_epi32(whole, up, whole, Set(1));
}

// One byte channel of r | g << 8 | b << 16 words, as floats: byte kShift / 8 of each word, moved
// down and zero-extended by one shuffle.
template <int kShift>
RIO10_AVX512 inline __m512 Channel(__m512i words) {
  constexpr auto lo = static_cast<long long>(ChannelPickWord(kShift, 0));
  constexpr auto hi = static_cast<long long>(ChannelPickWord(kShift, 1));
  return _mm512_cvtepi32_ps(
      _mm512_shuffle_epi8(words, _mm512_set_epi64(hi, lo, hi, lo, hi, lo, hi, lo)));
}

RIO10_AVX512 inline __m512i PackRgb(__m512i r, __m512i g, __m512i b) {
  return _mm512_or_si512(r, _mm512_or_si512(_mm512_slli_epi32(g, 8), _mm512_slli_epi32(b, 16)));
}

RIO10_AVX512 inline __m512i Gather(const std::uint32_t* base, __m512i index) {
  return _mm512_i32gather_epi32(index, base, 4);
}

RIO10_AVX512 inline __m512i Clamp(__m512i i, int hi) {
  return _mm512_min_epi32(_mm512_max_epi32(i, _mm512_setzero_si512()), Set(hi));
}

RIO10_AVX512 inline __m512 Floor(__m512 x) {
  return _mm512_roundscale_ps(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
}

// texture_sampling::BilinearTexel on 16 lanes (packed r | g << 8 | b << 16).
RIO10_AVX512 inline __m512i BilinearTexels(const texture_sampling::PackedTexture& texture, __m512 u,
                                           __m512 v) {
  const __m512 half = Set(0.5f), one = Set(1.0f);
  const __m512 x = _mm512_sub_ps(_mm512_mul_ps(u, Set(static_cast<float>(texture.width))), half);
  const __m512 y = _mm512_sub_ps(
      _mm512_mul_ps(_mm512_sub_ps(one, v), Set(static_cast<float>(texture.height))), half);
  const __m512 fx = Floor(x), fy = Floor(y);
  const __m512 ax = _mm512_sub_ps(x, fx), ay = _mm512_sub_ps(y, fy);
  const __m512i x0 = Clamp(_mm512_cvttps_epi32(fx), texture.width - 1);
  const __m512i x1 = Clamp(_mm512_cvttps_epi32(_mm512_add_ps(fx, one)), texture.width - 1);
  const __m512i y0 = Clamp(_mm512_cvttps_epi32(fy), texture.height - 1);
  const __m512i y1 = Clamp(_mm512_cvttps_epi32(_mm512_add_ps(fy, one)), texture.height - 1);
  const __m512i row0 = _mm512_mullo_epi32(y0, Set(texture.width));
  const __m512i row1 = _mm512_mullo_epi32(y1, Set(texture.width));
  const std::uint32_t* texels = texture.texels.data();
  const __m512i t00 = Gather(texels, _mm512_add_epi32(row0, x0));
  const __m512i t10 = Gather(texels, _mm512_add_epi32(row0, x1));
  const __m512i t01 = Gather(texels, _mm512_add_epi32(row1, x0));
  const __m512i t11 = Gather(texels, _mm512_add_epi32(row1, x1));
  auto mix = [&](__m512 c00, __m512 c10, __m512 c01, __m512 c11) RIO10_AVX512 {
    const __m512 top = _mm512_add_ps(c00, _mm512_mul_ps(_mm512_sub_ps(c10, c00), ax));
    const __m512 bottom = _mm512_add_ps(c01, _mm512_mul_ps(_mm512_sub_ps(c11, c01), ax));
    return RoundToBytes(_mm512_add_ps(top, _mm512_mul_ps(_mm512_sub_ps(bottom, top), ay)));
  };
  return PackRgb(mix(Channel<0>(t00), Channel<0>(t10), Channel<0>(t01), Channel<0>(t11)),
                 mix(Channel<8>(t00), Channel<8>(t10), Channel<8>(t01), Channel<8>(t11)),
                 mix(Channel<16>(t00), Channel<16>(t10), Channel<16>(t01), Channel<16>(t11)));
}

// Shades a traced packet: lanes 0-7 are pixels (col0 + i, row0), lanes 8-15 (col0 + i, row0 + 1);
// `rows` (1 or 2) of them are inside the tile, `count` columns.
RIO10_AVX512 void ShadePacket(const RTCRayHit16& rh, const int* valid, int col0, int row0, int rows,
                              int count, const ShadeSource& source, const ShadeTarget& target) {
  const __m512i geom = _mm512_load_si512(rh.hit.geomID);
  const __m512i asked = _mm512_load_si512(valid);
  const __mmask16 hit =
      _mm512_cmpneq_epi32_mask(geom, Set(static_cast<int>(RTC_INVALID_GEOMETRY_ID))) &
      _mm512_test_epi32_mask(asked, asked);
  // ray_trace::DepthMm
  const __m512 mm = _mm512_mul_ps(_mm512_load_ps(rh.ray.tfar), Set(1000.0f));
  const __mmask16 fits = _mm512_cmp_ps_mask(mm, Set(0.5f), _CMP_GE_OQ) &
                         _mm512_cmp_ps_mask(mm, Set(65535.5f), _CMP_LT_OQ);
  const __mmask16 shaded = hit & fits;  // what the scalar code writes
  const std::size_t p0 = static_cast<std::size_t>(row0) * target.width + col0;
  if (shaded == 0) {
    ClearRow(p0, count, target);
    if (rows == 2) ClearRow(p0 + target.width, count, target);
    return;
  }
  const __m512i whole = _mm512_cvttps_epi32(mm);
  const __m512 fraction = _mm512_sub_ps(mm, _mm512_cvtepi32_ps(whole));
  const __mmask16 up = _mm512_cmp_ps_mask(fraction, Set(0.5f), _CMP_GE_OQ);
  const __m512i depth =
      _mm512_maskz_mov_epi32(shaded, _mm512_mask_add_epi32(whole, up, whole, Set(1)));
  // Lanes not shaded read triangle 0 (there is one: something was traced) and write 0.
  const __m512i prim = _mm512_maskz_mov_epi32(shaded, _mm512_load_si512(rh.hit.primID));
  const __m512i corner0 = _mm512_add_epi32(prim, _mm512_add_epi32(prim, prim));
  // Most packets (about 9 in 10) lie on one triangle: its corner attributes are then loaded once
  // and broadcast instead of gathered per lane.
  const std::uint32_t first_prim = rh.hit.primID[__builtin_ctz(shaded)];
  const bool one_triangle =
      _mm512_mask_cmpneq_epi32_mask(shaded, prim, Set(static_cast<int>(first_prim))) == 0;
  const std::size_t first_corner = std::size_t{3} * first_prim;
  const __m512 u = _mm512_load_ps(rh.hit.u), v = _mm512_load_ps(rh.hit.v);
  const __m512 w0 = _mm512_sub_ps(_mm512_sub_ps(Set(1.0f), u), v);

  __m512i rgb = _mm512_setzero_si512(), ids = _mm512_setzero_si512();
  if (target.color != nullptr) {
    if (source.corner_uvs != nullptr) {
      __m512 uv[6];  // s0 t0 s1 t1 s2 t2
      if (one_triangle) {
        for (int k = 0; k < 6; ++k) uv[k] = Set(source.corner_uvs[2 * first_corner + k]);
      } else {
        const __m512i uv0 = _mm512_add_epi32(corner0, corner0);  // s of corner 0; t follows
        for (int k = 0; k < 6; ++k) {
          uv[k] = _mm512_i32gather_ps(_mm512_add_epi32(uv0, Set(k)), source.corner_uvs, 4);
        }
      }
      // (w0 * uv0 + u * uv1) + v * uv2 per component, as Eigen evaluates it.
      auto mix = [&](__m512 a, __m512 b, __m512 c) RIO10_AVX512 {
        return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(w0, a), _mm512_mul_ps(u, b)),
                             _mm512_mul_ps(v, c));
      };
      rgb = BilinearTexels(*source.texture, mix(uv[0], uv[2], uv[4]), mix(uv[1], uv[3], uv[5]));
    } else if (source.corner_colors != nullptr) {
      __m512i a, b, d;  // corners 0, 1, 2
      if (one_triangle) {
        const std::uint32_t* c = source.corner_colors + first_corner;
        a = Set(static_cast<int>(c[0])), b = Set(static_cast<int>(c[1]));
        d = Set(static_cast<int>(c[2]));
      } else {
        a = Gather(source.corner_colors, corner0);
        b = Gather(source.corner_colors, _mm512_add_epi32(corner0, Set(1)));
        d = Gather(source.corner_colors, _mm512_add_epi32(corner0, Set(2)));
      }
      auto mix = [&](__m512 x, __m512 y, __m512 z) RIO10_AVX512 {
        return RoundToBytes(_mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(w0, x), _mm512_mul_ps(u, y)),
                                          _mm512_mul_ps(v, z)));
      };
      rgb = PackRgb(mix(Channel<0>(a), Channel<0>(b), Channel<0>(d)),
                    mix(Channel<8>(a), Channel<8>(b), Channel<8>(d)),
                    mix(Channel<16>(a), Channel<16>(b), Channel<16>(d)));
    } else {
      rgb = Set(128 | 128 << 8 | 128 << 16);
    }
    rgb = _mm512_maskz_mov_epi32(shaded, rgb);
  }
  if (source.corner_ids != nullptr &&
      (target.instance_ids != nullptr || target.class_ids != nullptr)) {
    // ray_trace::NearestCorner
    const __mmask16 u_wins = _mm512_cmp_ps_mask(u, w0, _CMP_GT_OQ);
    const __m512 best_w = _mm512_mask_blend_ps(u_wins, w0, u);
    const __mmask16 v_wins = _mm512_cmp_ps_mask(v, best_w, _CMP_GT_OQ);
    const __m512i corner =
        _mm512_mask_mov_epi32(_mm512_maskz_mov_epi32(u_wins, Set(1)), v_wins, Set(2));
    const __m512i corner_ids =
        one_triangle ? _mm512_permutexvar_epi32(
                           corner, _mm512_maskz_loadu_epi32(0x7, source.corner_ids + first_corner))
                     : Gather(source.corner_ids, _mm512_add_epi32(corner0, corner));
    ids = _mm512_maskz_mov_epi32(shaded, corner_ids);
  }
  const __m512i instance = _mm512_and_si512(ids, Set(0xFFFF));
  const __m512i klass = _mm512_srli_epi32(ids, 16);
  StoreRow(p0, count, _mm512_castsi512_si256(depth), _mm512_castsi512_si256(rgb),
           _mm512_castsi512_si256(instance), _mm512_castsi512_si256(klass), target);
  if (rows == 2) {
    StoreRow(p0 + target.width, count, _mm512_extracti64x4_epi64(depth, 1),
             _mm512_extracti64x4_epi64(rgb, 1), _mm512_extracti64x4_epi64(instance, 1),
             _mm512_extracti64x4_epi64(klass, 1), target);
  }
}

// lane_rows.h's SetUpRow for both rows at once, in whole 512-bit stores: Embree loads each field
// of the packet in one 512-bit load, which two 256-bit stores could not forward to.
RIO10_AVX512 inline void SetUpPacket(const RayCamera& cam, int col0, int row0, __m512i valid_lanes,
                                     RTCRayHit16& rh, int* valid) {
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 2, 3, 4, 5, 6, 7);
  const __m512 fc = _mm512_cvtepi32_ps(_mm512_add_epi32(Set(col0), lane));
  const __m512 fr = _mm512_mask_blend_ps(0xFF00, Set(static_cast<float>(row0)),
                                         Set(static_cast<float>(row0 + 1)));
  _mm512_store_si512(valid, valid_lanes);
  _mm512_store_ps(rh.ray.org_x, Set(cam.org[0]));
  _mm512_store_ps(rh.ray.org_y, Set(cam.org[1]));
  _mm512_store_ps(rh.ray.org_z, Set(cam.org[2]));
  auto dir = [&](int k) RIO10_AVX512 {
    return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(fc, Set(cam.dir_col[k])),
                                       _mm512_mul_ps(fr, Set(cam.dir_row[k]))),
                         Set(cam.dir_base[k]));
  };
  _mm512_store_ps(rh.ray.dir_x, dir(0));
  _mm512_store_ps(rh.ray.dir_y, dir(1));
  _mm512_store_ps(rh.ray.dir_z, dir(2));
  _mm512_store_ps(rh.ray.tnear, Set(cam.near_m));
  _mm512_store_ps(rh.ray.tfar, Set(cam.far_m));
  _mm512_store_ps(rh.ray.time, _mm512_setzero_ps());
  _mm512_store_si512(rh.ray.mask, Set(-1));
  _mm512_store_si512(rh.ray.id, _mm512_setzero_si512());
  _mm512_store_si512(rh.ray.flags, _mm512_setzero_si512());
  const __m512i invalid_id = Set(static_cast<int>(RTC_INVALID_GEOMETRY_ID));
  _mm512_store_si512(rh.hit.geomID, invalid_id);
  _mm512_store_si512(rh.hit.primID, invalid_id);
  _mm512_store_si512(rh.hit.instID[0], invalid_id);
}

}  // namespace

RIO10_AVX512 void TraceTileAvx512(RTCScene scene, RTCIntersectContext& context,
                                  const RayCamera& cam, const PixelRect& tile,
                                  const ShadeSource& source, const ShadeTarget& target) {
  static_assert(ray_trace::kPacketCols == 8 && ray_trace::kPacketRows == 2);
  const int col1 = tile.col1, row1 = tile.row1;
  for (int pr0 = tile.row0; pr0 < row1; pr0 += ray_trace::kPacketRows) {
    for (int pc0 = tile.col0; pc0 < col1; pc0 += ray_trace::kPacketCols) {
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      const __m256i inside = ColumnsInside(pc0, col1);
      const __m512i valid_lanes = _mm512_inserti64x4(
          _mm512_castsi256_si512(inside), pr0 + 1 < row1 ? inside : _mm256_setzero_si256(), 1);
      SetUpPacket(cam, pc0, pr0, valid_lanes, rh, valid);
      rtcIntersect16(valid, scene, &context, &rh);
      ShadePacket(rh, valid, pc0, pr0, pr0 + 1 < row1 ? 2 : 1,
                  std::min(ray_trace::kPacketCols, col1 - pc0), source, target);
    }
  }
}

}  // namespace rio10::lane_shading::rows
