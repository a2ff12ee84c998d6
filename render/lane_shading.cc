// The 8-lane (AVX2) shading, the corner tables and the run-time choice of render/lane_shading.h.
#include "render/lane_shading.h"

#include <immintrin.h>

#include <algorithm>
#include <limits>

#include "metrics/base/simd.h"
#include "render/lane_rows.h"

namespace rio10::lane_shading {
namespace {

using ray_trace::PixelRect;
using ray_trace::RayCamera;
using rows::ChannelPickWord;
using rows::ClearRow;
using rows::ColumnsInside;
using rows::SetUpRow;
using rows::StoreRow;

// texture_sampling::RoundToByte on eight lanes, as 32-bit integers.
RIO10_AVX2 inline __m256i RoundToBytes(__m256 x) {
  // max(x, 0) is 0 for NaN (the second operand) and for x <= 0, as the scalar rule gives.
  const __m256 clamped =
      _mm256_min_ps(_mm256_max_ps(x, _mm256_setzero_ps()), _mm256_set1_ps(255.0f));
  const __m256i whole = _mm256_cvttps_epi32(clamped);
  const __m256 fraction = _mm256_sub_ps(clamped, _mm256_cvtepi32_ps(whole));
  const __m256i up = _mm256_castps_si256(_mm256_cmp_ps(fraction, _mm256_set1_ps(0.5f), _CMP_GE_OQ));
  return _mm256_sub_epi32(whole, up);  // up is -1 where the fraction rounds up
}

// One byte channel of r | g << 8 | b << 16 words, as floats, by one shuffle.
template <int kShift>
RIO10_AVX2 inline __m256 Channel(__m256i words) {
  constexpr auto lo = static_cast<long long>(ChannelPickWord(kShift, 0));
  constexpr auto hi = static_cast<long long>(ChannelPickWord(kShift, 1));
  return _mm256_cvtepi32_ps(_mm256_shuffle_epi8(words, _mm256_setr_epi64x(lo, hi, lo, hi)));
}

RIO10_AVX2 inline __m256i PackRgb(__m256i r, __m256i g, __m256i b) {
  return _mm256_or_si256(r, _mm256_or_si256(_mm256_slli_epi32(g, 8), _mm256_slli_epi32(b, 16)));
}

RIO10_AVX2 inline __m256i Gather(const std::uint32_t* base, __m256i index) {
  return _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), index, 4);
}

RIO10_AVX2 inline __m256i Clamp(__m256i i, int hi) {
  return _mm256_min_epi32(_mm256_max_epi32(i, _mm256_setzero_si256()), _mm256_set1_epi32(hi));
}

// texture_sampling::BilinearTexel on eight lanes (packed r | g << 8 | b << 16).
RIO10_AVX2 inline __m256i BilinearTexels(const texture_sampling::PackedTexture& texture, __m256 u,
                                         __m256 v) {
  const __m256 half = _mm256_set1_ps(0.5f), one = _mm256_set1_ps(1.0f);
  const __m256 x =
      _mm256_sub_ps(_mm256_mul_ps(u, _mm256_set1_ps(static_cast<float>(texture.width))), half);
  const __m256 y = _mm256_sub_ps(
      _mm256_mul_ps(_mm256_sub_ps(one, v), _mm256_set1_ps(static_cast<float>(texture.height))),
      half);
  const __m256 fx = _mm256_floor_ps(x), fy = _mm256_floor_ps(y);
  const __m256 ax = _mm256_sub_ps(x, fx), ay = _mm256_sub_ps(y, fy);
  // cvtt gives INT_MIN for NaN and out-of-range values, as the scalar static_cast<int> does here.
  const __m256i x0 = Clamp(_mm256_cvttps_epi32(fx), texture.width - 1);
  const __m256i x1 = Clamp(_mm256_cvttps_epi32(_mm256_add_ps(fx, one)), texture.width - 1);
  const __m256i y0 = Clamp(_mm256_cvttps_epi32(fy), texture.height - 1);
  const __m256i y1 = Clamp(_mm256_cvttps_epi32(_mm256_add_ps(fy, one)), texture.height - 1);
  const __m256i width = _mm256_set1_epi32(texture.width);
  const __m256i row0 = _mm256_mullo_epi32(y0, width), row1 = _mm256_mullo_epi32(y1, width);
  const std::uint32_t* texels = texture.texels.data();
  const __m256i t00 = Gather(texels, _mm256_add_epi32(row0, x0));
  const __m256i t10 = Gather(texels, _mm256_add_epi32(row0, x1));
  const __m256i t01 = Gather(texels, _mm256_add_epi32(row1, x0));
  const __m256i t11 = Gather(texels, _mm256_add_epi32(row1, x1));
  auto mix = [&](__m256 c00, __m256 c10, __m256 c01, __m256 c11) RIO10_AVX2 {
    const __m256 top = _mm256_add_ps(c00, _mm256_mul_ps(_mm256_sub_ps(c10, c00), ax));
    const __m256 bottom = _mm256_add_ps(c01, _mm256_mul_ps(_mm256_sub_ps(c11, c01), ax));
    return RoundToBytes(_mm256_add_ps(top, _mm256_mul_ps(_mm256_sub_ps(bottom, top), ay)));
  };
  return PackRgb(mix(Channel<0>(t00), Channel<0>(t10), Channel<0>(t01), Channel<0>(t11)),
                 mix(Channel<8>(t00), Channel<8>(t10), Channel<8>(t01), Channel<8>(t11)),
                 mix(Channel<16>(t00), Channel<16>(t10), Channel<16>(t01), Channel<16>(t11)));
}

// ray_trace::DepthMm on eight lanes where `fits` (set here) is all ones, else garbage.
RIO10_AVX2 inline __m256i DepthMm(__m256 z_m, __m256i& fits) {
  const __m256 mm = _mm256_mul_ps(z_m, _mm256_set1_ps(1000.0f));
  fits =
      _mm256_castps_si256(_mm256_and_ps(_mm256_cmp_ps(mm, _mm256_set1_ps(0.5f), _CMP_GE_OQ),
                                        _mm256_cmp_ps(mm, _mm256_set1_ps(65535.5f), _CMP_LT_OQ)));
  const __m256i whole = _mm256_cvttps_epi32(mm);
  const __m256 fraction = _mm256_sub_ps(mm, _mm256_cvtepi32_ps(whole));
  const __m256i up = _mm256_castps_si256(_mm256_cmp_ps(fraction, _mm256_set1_ps(0.5f), _CMP_GE_OQ));
  return _mm256_sub_epi32(whole, up);
}

// ray_trace::NearestCorner on eight lanes, given w0 = 1 - u - v.
RIO10_AVX2 inline __m256i NearestCorner(__m256 w0, __m256 u, __m256 v) {
  const __m256 u_wins = _mm256_cmp_ps(u, w0, _CMP_GT_OQ);
  const __m256 best_w = _mm256_blendv_ps(w0, u, u_wins);
  const __m256 v_wins = _mm256_cmp_ps(v, best_w, _CMP_GT_OQ);
  const __m256i one = _mm256_set1_epi32(1), two = _mm256_set1_epi32(2);
  const __m256i best = _mm256_and_si256(_mm256_castps_si256(u_wins), one);
  return _mm256_blendv_epi8(best, two, _mm256_castps_si256(v_wins));
}

// Shades lanes [lane0, lane0 + 8) of a traced packet: pixels (col0 + i, row) for i < count.
template <typename RayHit>
RIO10_AVX2 void ShadeRow(const RayHit& rh, const int* valid, int lane0, int col0, int row,
                         int count, const ShadeSource& source, const ShadeTarget& target) {
  const __m256i invalid = _mm256_set1_epi32(static_cast<int>(RTC_INVALID_GEOMETRY_ID));
  const __m256i geom = _mm256_load_si256(reinterpret_cast<const __m256i*>(&rh.hit.geomID[lane0]));
  const __m256i asked = _mm256_load_si256(reinterpret_cast<const __m256i*>(&valid[lane0]));
  const __m256i hit = _mm256_andnot_si256(_mm256_cmpeq_epi32(geom, invalid), asked);
  __m256i fits;
  const __m256i depth_or_far = DepthMm(_mm256_load_ps(&rh.ray.tfar[lane0]), fits);
  const __m256i shaded = _mm256_and_si256(hit, fits);  // what the scalar code writes
  const __m256i depth = _mm256_and_si256(depth_or_far, shaded);
  if (_mm256_testz_si256(shaded, shaded)) {
    ClearRow(static_cast<std::size_t>(row) * target.width + col0, count, target);
    return;
  }
  // Lanes not shaded read triangle 0 (there is one: something was traced) and write 0.
  const __m256i prim = _mm256_and_si256(
      _mm256_load_si256(reinterpret_cast<const __m256i*>(&rh.hit.primID[lane0])), shaded);
  const __m256i corner0 = _mm256_add_epi32(prim, _mm256_add_epi32(prim, prim));
  // Most rows lie on one triangle: its corner attributes are then loaded once and broadcast
  // instead of gathered per lane.
  const int first_lane = __builtin_ctz(_mm256_movemask_ps(_mm256_castsi256_ps(shaded)));
  const std::uint32_t first_prim = rh.hit.primID[lane0 + first_lane];
  const __m256i on_first =
      _mm256_cmpeq_epi32(prim, _mm256_set1_epi32(static_cast<int>(first_prim)));
  const bool one_triangle = _mm256_testc_si256(on_first, shaded) != 0;  // no shaded lane off it
  const std::size_t first_corner = std::size_t{3} * first_prim;
  const __m256 u = _mm256_load_ps(&rh.hit.u[lane0]), v = _mm256_load_ps(&rh.hit.v[lane0]);
  const __m256 w0 = _mm256_sub_ps(_mm256_sub_ps(_mm256_set1_ps(1.0f), u), v);

  __m256i rgb = _mm256_setzero_si256(), ids = _mm256_setzero_si256();
  if (target.color != nullptr) {
    if (source.corner_uvs != nullptr) {
      __m256 uv[6];  // s0 t0 s1 t1 s2 t2
      if (one_triangle) {
        for (int k = 0; k < 6; ++k) uv[k] = _mm256_set1_ps(source.corner_uvs[2 * first_corner + k]);
      } else {
        const __m256i uv0 = _mm256_add_epi32(corner0, corner0);  // s of corner 0; t follows
        for (int k = 0; k < 6; ++k) {
          uv[k] = _mm256_i32gather_ps(source.corner_uvs,
                                      _mm256_add_epi32(uv0, _mm256_set1_epi32(k)), 4);
        }
      }
      // (w0 * uv0 + u * uv1) + v * uv2 per component, as Eigen evaluates it.
      auto mix = [&](__m256 a, __m256 b, __m256 c) RIO10_AVX2 {
        return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(w0, a), _mm256_mul_ps(u, b)),
                             _mm256_mul_ps(v, c));
      };
      rgb = BilinearTexels(*source.texture, mix(uv[0], uv[2], uv[4]), mix(uv[1], uv[3], uv[5]));
    } else if (source.corner_colors != nullptr) {
      __m256i a, b, d;  // corners 0, 1, 2
      if (one_triangle) {
        const std::uint32_t* c = source.corner_colors + first_corner;
        a = _mm256_set1_epi32(static_cast<int>(c[0]));
        b = _mm256_set1_epi32(static_cast<int>(c[1]));
        d = _mm256_set1_epi32(static_cast<int>(c[2]));
      } else {
        a = Gather(source.corner_colors, corner0);
        b = Gather(source.corner_colors, _mm256_add_epi32(corner0, _mm256_set1_epi32(1)));
        d = Gather(source.corner_colors, _mm256_add_epi32(corner0, _mm256_set1_epi32(2)));
      }
      auto mix = [&](__m256 x, __m256 y, __m256 z) RIO10_AVX2 {
        return RoundToBytes(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(w0, x), _mm256_mul_ps(u, y)),
                                          _mm256_mul_ps(v, z)));
      };
      rgb = PackRgb(mix(Channel<0>(a), Channel<0>(b), Channel<0>(d)),
                    mix(Channel<8>(a), Channel<8>(b), Channel<8>(d)),
                    mix(Channel<16>(a), Channel<16>(b), Channel<16>(d)));
    } else {
      rgb = _mm256_set1_epi32(128 | 128 << 8 | 128 << 16);
    }
    rgb = _mm256_and_si256(rgb, shaded);
  }
  if (source.corner_ids != nullptr &&
      (target.instance_ids != nullptr || target.class_ids != nullptr)) {
    const __m256i corner = NearestCorner(w0, u, v);
    // One triangle: its three ids (the lanes past them are not read) permuted by corner.
    const __m256i corner_ids =
        one_triangle ? _mm256_permutevar8x32_epi32(
                           _mm256_maskload_epi32(
                               reinterpret_cast<const int*>(source.corner_ids + first_corner),
                               _mm256_setr_epi32(-1, -1, -1, 0, 0, 0, 0, 0)),
                           corner)
                     : Gather(source.corner_ids, _mm256_add_epi32(corner0, corner));
    ids = _mm256_and_si256(corner_ids, shaded);
  }
  const __m256i low16 = _mm256_set1_epi32(0xFFFF);
  const __m256i instance = _mm256_and_si256(ids, low16), klass = _mm256_srli_epi32(ids, 16);

  StoreRow(static_cast<std::size_t>(row) * target.width + col0, count, depth, rgb, instance, klass,
           target);
}

// ray_trace::TraceTilePackets with the rays generated and the hits shaded in lanes: a packet's
// lanes 0-7 are pixels (pc0 .. pc0 + 7, pr0), lanes 8-15 the same columns of row pr0 + 1.
RIO10_AVX2 void TraceTile(RTCScene scene, RTCIntersectContext& context, const RayCamera& cam,
                          const PixelRect& tile, const ShadeSource& source,
                          const ShadeTarget& target) {
  static_assert(ray_trace::kPacketCols == 8 && ray_trace::kPacketRows == 2);
  const int col1 = tile.col1, row1 = tile.row1;
  for (int pr0 = tile.row0; pr0 < row1; pr0 += ray_trace::kPacketRows) {
    for (int pc0 = tile.col0; pc0 < col1; pc0 += ray_trace::kPacketCols) {
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      const __m256i inside = ColumnsInside(pc0, col1);
      SetUpRow(cam, pc0, pr0, inside, 0, rh, valid);
      SetUpRow(cam, pc0, pr0 + 1, pr0 + 1 < row1 ? inside : _mm256_setzero_si256(), 8, rh, valid);
      rtcIntersect16(valid, scene, &context, &rh);
      const int count = std::min(ray_trace::kPacketCols, col1 - pc0);
      ShadeRow(rh, valid, 0, pc0, pr0, count, source, target);
      if (pr0 + 1 < row1) ShadeRow(rh, valid, 8, pc0, pr0 + 1, count, source, target);
    }
  }
}

}  // namespace

CornerTables MakeCornerTables(const Mesh& mesh, const std::vector<unsigned>& index_buffer) {
  CornerTables tables;
  if (!mesh.vertex_colors.empty()) {
    tables.colors.reserve(index_buffer.size());
    for (const unsigned vertex : index_buffer) {
      const Rgb8& c = mesh.vertex_colors[vertex];
      tables.colors.push_back(c.r | static_cast<std::uint32_t>(c.g) << 8 |
                              static_cast<std::uint32_t>(c.b) << 16);
    }
  }
  const bool has_instances = !mesh.vertex_instance_ids.empty();
  const bool has_classes = !mesh.vertex_class_ids.empty();
  if (has_instances || has_classes) {
    tables.ids.reserve(index_buffer.size());
    for (const unsigned vertex : index_buffer) {
      const std::uint32_t instance = has_instances ? mesh.vertex_instance_ids[vertex] : 0;
      const std::uint32_t klass = has_classes ? mesh.vertex_class_ids[vertex] : 0;
      tables.ids.push_back(instance | klass << 16);
    }
  }
  return tables;
}

int AvailableLanes() {
  switch (DetectSimdWidth()) {
    case SimdWidth::kAvx512:
      return 16;
    case SimdWidth::kAvx2:
      return 8;
    case SimdWidth::kScalar:
      break;
  }
  return 0;
}

bool Addressable(std::size_t triangle_count, const texture_sampling::PackedTexture& texture) {
  constexpr std::size_t kMax = std::numeric_limits<int>::max();
  return triangle_count <= kMax / 6 && texture.texels.size() <= kMax;
}

void TracePackets(RTCScene scene, const RayCamera& cam, const PixelRect& rect,
                  const ShadeSource& source, const ShadeTarget& target, int lanes) {
  ray_trace::ForEachTile(rect, RayMode::kPackets16,
                         [&](RTCIntersectContext& context, const PixelRect& tile) {
                           if (lanes == 16) {
                             rows::TraceTileAvx512(scene, context, cam, tile, source, target);
                           } else {
                             TraceTile(scene, context, cam, tile, source, target);
                           }
                         });
}

}  // namespace rio10::lane_shading
