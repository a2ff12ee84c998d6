// PoseNovelity of stats.txt (docs/METRICS.md): the smallest mean pixel displacement between a
// query view and any training view, min_j DCRE(D, P, P_j) * sqrt(W^2 + H^2), in pixels.
//
// The exact minimum without visiting every (training pose, pixel) pair:
//   1. The query's valid pixels are grouped into square tiles (fine 8 px, coarse 64 px); each
//      keeps the box of its pixels in (col, row, inverse depth w = 1 / d) and its valid count.
//   2. Lower bound per tile and training pose. With q = (col, row, w), the point's estimated
//      camera coordinates are d (A(q), C(q), B(q)) with A, B, C affine in q, and the
//      displacement is du = (fx A + (cx - col) B) / B, dv = (fy C + (cy - row) B) / B. The
//      numerators are affine in q plus one bilinear term bounded by the tile's half width times
//      the half range of B, so their ranges over the box are exact up to that small term; the
//      distance of the (du, dv) range from 0 bounds every pixel's displacement from below (no
//      bound when B may change sign over the tile). Summed over tiles: a lower bound of the
//      pose's DCRE sum, within ~1-2 px per pixel of the true one for nearby poses.
//   3. Poses are visited in the order of an estimate (coarse tile centres' displacements). A
//      pose is skipped when its coarse, then its fine bound exceeds the best sum found so far
//      (with a 1e-7 relative margin, far above the rounding of either sum). Otherwise its rows
//      are summed with the DCRE pixel arithmetic band by band (8 rows, the fine tiles' rows),
//      the bands with the largest estimate-minus-bound gap first, and the pose is abandoned as
//      soon as the bands summed plus the bounds of the others exceed the best: the exact sum is
//      at least that, so this is exact too (the "partial sum exceeds the best", with
//      the bound of the rows not yet summed added).
//   4. A pose whose band sums do not exceed the best is summed again by the whole-image DCRE
//      kernel (metrics/dcre.h SumClampedPixelDisplacement, the additions in Dcre()'s order)
//      and divided exactly as Dcre() does, so the result is bit-identical to the brute force
//      PoseNoveltyBruteForcePx (tested, including ties and a training pose equal to the query).
#pragma once

#include <cstdint>
#include <span>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"
#include "metrics/camera.h"
#include "metrics/dcre.h"

namespace rio10 {

struct PoseNoveltyOptions {
  int fine_tile_px = 8;
  int coarse_tile_px = 64;  // rounded down to a multiple of fine_tile_px
  DcreOptions dcre;         // passed to the DCRE kernel (X'z <= 0 follows the same arithmetic)
};

// What the search did (for benchmarks and tests).
struct PoseNoveltyStats {
  std::int64_t candidates = 0;
  std::int64_t pruned_by_coarse_bound = 0;
  std::int64_t pruned_by_fine_bound = 0;
  std::int64_t summed = 0;         // reached the pixel kernel (band sums or whole image)
  std::int64_t stopped_early = 0;  // of those, abandoned part way
  std::int64_t bands_summed = 0;   // 8-row bands summed by the band kernel, over all poses
  std::int64_t full_sums = 0;      // whole-image kernel runs (the first pose, near-best ones)
  std::int64_t best_index = -1;    // index of a minimising training pose
};

// `depth_mm`: the query frame's rendered depth (W x H, mm, 0 = none); `intrinsics`: the
// sequence's (scaled to the depth map as DCRE does); `world_from_cam`: the query pose;
// `training_world_from_cam`: every training pose. Error when the depth map has no valid pixel,
// the intrinsics are degenerate, or there is no training pose. Thread-safe, no shared state.
Expected<double> PoseNoveltyPx(DepthView depth_mm, const Intrinsics& intrinsics,
                               const Pose& world_from_cam,
                               std::span<const Pose> training_world_from_cam,
                               const PoseNoveltyOptions& options = {},
                               PoseNoveltyStats* stats = nullptr);

// The definition itself: min over j of Dcre(depth, K, P, P_j) * diagonal. The reference.
Expected<double> PoseNoveltyBruteForcePx(DepthView depth_mm, const Intrinsics& intrinsics,
                                         const Pose& world_from_cam,
                                         std::span<const Pose> training_world_from_cam,
                                         const DcreOptions& options = {});

}  // namespace rio10
