// Ray casting of one camera against an Embree scene, shared by RenderScene::Render and
// RenderScene::Visibility (render/render_scene.h): ray generation, 8x8 tiles in parallel,
// 16-ray packets or single rays, and what a hit means for a depth pixel and an id pixel.
#pragma once

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "metrics/camera.h"
#include "render/render_scene.h"

namespace rio10::ray_trace {

constexpr int kTilePx = 8;  // tiles of 8x8 pixels = four 16-ray packets
constexpr int kPacketCols = 8, kPacketRows = 16 / kPacketCols;  // 8x2 (4x4 measured no faster)

// Flush denormals to zero on the calling render thread (Embree's recommendation) and restore
// the caller's floating-point mode afterwards, so other work on the same TBB worker is unaffected.
class FlushDenormalsScope {
 public:
  FlushDenormalsScope() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushDenormalsScope() { _mm_setcsr(saved_); }
  FlushDenormalsScope(const FlushDenormalsScope&) = delete;
  FlushDenormalsScope& operator=(const FlushDenormalsScope&) = delete;

 private:
  unsigned int saved_;
};

// A pixel rectangle [col0, col1) x [row0, row1).
struct PixelRect {
  int col0 = 0, row0 = 0, col1 = 0, row1 = 0;
  bool empty() const { return col1 <= col0 || row1 <= row0; }
};

// What the shading callbacks get for a pixel that hit something.
struct Hit {
  float t = 0;  // camera z in metres (the ray direction has camera z = 1)
  unsigned prim = 0;
  float u = 0, v = 0;
};

// The camera as float constants for ray generation: direction in world of pixel (col, row) is
// col * dir_col + row * dir_row + dir_base.
struct RayCamera {
  float org[3];
  float dir_col[3], dir_row[3], dir_base[3];
  float near_m, far_m;
};

// Throws std::invalid_argument for a non-positive focal length or image size, or bad near/far.
RayCamera MakeRayCamera(const Intrinsics& k, const Pose& world_from_cam, double near_m,
                        double far_m);

// One ray per pixel of `tile`.
template <typename Shade>
void TraceTileSingleRays(RTCScene scene, RTCIntersectContext& context, const RayCamera& cam,
                         const PixelRect& tile, const Shade& shade) {
  for (int row = tile.row0; row < tile.row1; ++row) {
    for (int col = tile.col0; col < tile.col1; ++col) {
      RTCRayHit rh;
      rh.ray.org_x = cam.org[0];
      rh.ray.org_y = cam.org[1];
      rh.ray.org_z = cam.org[2];
      const float fc = static_cast<float>(col), fr = static_cast<float>(row);
      rh.ray.dir_x = fc * cam.dir_col[0] + fr * cam.dir_row[0] + cam.dir_base[0];
      rh.ray.dir_y = fc * cam.dir_col[1] + fr * cam.dir_row[1] + cam.dir_base[1];
      rh.ray.dir_z = fc * cam.dir_col[2] + fr * cam.dir_row[2] + cam.dir_base[2];
      rh.ray.tnear = cam.near_m;
      rh.ray.tfar = cam.far_m;
      rh.ray.time = 0;
      rh.ray.mask = 0xFFFFFFFFu;  // Debian's Embree has ray masks: mask 0 misses all
      rh.ray.id = 0;
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &rh);
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        shade(col, row, Hit{rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v});
      }
    }
  }
}

// Packets of kPacketCols x kPacketRows pixels over the tile; lanes outside it are masked off.
template <typename Shade>
void TraceTilePackets(RTCScene scene, RTCIntersectContext& context, const RayCamera& cam,
                      const PixelRect& tile, const Shade& shade) {
  // Locals, not tile's members: the int stores to valid[] below could alias those, which
  // keeps the compiler from vectorising the packet set-up (see docs/PERFORMANCE.md, Renderer).
  const int col1 = tile.col1, row1 = tile.row1;
  for (int pr0 = tile.row0; pr0 < row1; pr0 += kPacketRows) {
    for (int pc0 = tile.col0; pc0 < col1; pc0 += kPacketCols) {
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      for (int i = 0; i < 16; ++i) {
        const int col = pc0 + i % kPacketCols;
        const int row = pr0 + i / kPacketCols;
        valid[i] = (col < col1 && row < row1) ? -1 : 0;
        const float fc = static_cast<float>(col), fr = static_cast<float>(row);
        rh.ray.org_x[i] = cam.org[0];
        rh.ray.org_y[i] = cam.org[1];
        rh.ray.org_z[i] = cam.org[2];
        rh.ray.dir_x[i] = fc * cam.dir_col[0] + fr * cam.dir_row[0] + cam.dir_base[0];
        rh.ray.dir_y[i] = fc * cam.dir_col[1] + fr * cam.dir_row[1] + cam.dir_base[1];
        rh.ray.dir_z[i] = fc * cam.dir_col[2] + fr * cam.dir_row[2] + cam.dir_base[2];
        rh.ray.tnear[i] = cam.near_m;
        rh.ray.tfar[i] = cam.far_m;
        rh.ray.time[i] = 0;
        rh.ray.mask[i] = 0xFFFFFFFFu;
        rh.ray.id[i] = 0;
        rh.ray.flags[i] = 0;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &context, &rh);
      for (int i = 0; i < 16; ++i) {
        if (valid[i] == 0 || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
        shade(pc0 + i % kPacketCols, pr0 + i / kPacketCols,
              Hit{rh.ray.tfar[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i]});
      }
    }
  }
}

// Calls trace_tile(context, tile) for every 8x8 tile of `rect`, in parallel over the tiles, each
// TBB task with denormals flushed and its own intersect context (coherent for packets).
template <typename TraceTile>
void ForEachTile(const PixelRect& rect, RayMode mode, const TraceTile& trace_tile) {
  if (rect.empty()) return;
  const int tiles_x = (rect.col1 - rect.col0 + kTilePx - 1) / kTilePx;
  const int tiles_y = (rect.row1 - rect.row0 + kTilePx - 1) / kTilePx;
  const int tile_count = tiles_x * tiles_y;
  tbb::parallel_for(tbb::blocked_range<int>(0, tile_count, 4),
                    [&](const tbb::blocked_range<int>& range) {
                      FlushDenormalsScope flush;
                      RTCIntersectContext context;
                      rtcInitIntersectContext(&context);
                      if (mode == RayMode::kPackets16)
                        context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                      for (int tile = range.begin(); tile != range.end(); ++tile) {
                        const int tc0 = rect.col0 + (tile % tiles_x) * kTilePx;
                        const int tr0 = rect.row0 + (tile / tiles_x) * kTilePx;
                        const PixelRect tile_rect{tc0, tr0, std::min(tc0 + kTilePx, rect.col1),
                                                  std::min(tr0 + kTilePx, rect.row1)};
                        trace_tile(context, tile_rect);
                      }
                    });
}

// Traces every pixel of `rect` against `scene`, calling shade(col, row, hit) for pixels that hit
// a surface with near <= z <= far (in parallel over 8x8 tiles; `shade` must be thread-safe for
// distinct pixels).
template <typename Shade>
void Trace(RTCScene scene, const RayCamera& cam, const PixelRect& rect, RayMode mode,
           const Shade& shade) {
  ForEachTile(rect, mode, [&](RTCIntersectContext& context, const PixelRect& tile) {
    if (mode == RayMode::kSingleRays) {
      TraceTileSingleRays(scene, context, cam, tile, shade);
    } else {
      TraceTilePackets(scene, context, cam, tile, shade);
    }
  });
}

// Depth in millimetres, rounded to nearest (halves away from zero, as std::round, but inline:
// the fraction of a float below 65536 is exact); 0 when it does not fit in 16 bits.
inline std::uint16_t DepthMm(float z_m) {
  const float mm = z_m * 1000.0f;
  if (!(mm >= 0.5f) || mm >= 65535.5f) return 0;  // rounds below 1 or above 65535 (NaN too)
  const int whole = static_cast<int>(mm);
  return static_cast<std::uint16_t>(whole + (mm - static_cast<float>(whole) >= 0.5f ? 1 : 0));
}

// The corner (0, 1, 2) with the largest barycentric weight; ties go to the first.
inline int NearestCorner(float u, float v) {
  const float w0 = 1.0f - u - v;
  int best = 0;
  float best_w = w0;
  if (u > best_w) {
    best = 1;
    best_w = u;
  }
  if (v > best_w) best = 2;
  return best;
}

}  // namespace rio10::ray_trace
