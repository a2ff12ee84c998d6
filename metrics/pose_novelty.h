// PoseNovelity of stats.txt (SPEC section 5): the smallest mean pixel displacement between a
// query view and any training view, min_j DCRE(D, P, P_j) * sqrt(W^2 + H^2), in pixels.
//
// The exact minimum without visiting every (training pose, pixel) pair:
//   1. The query's valid pixels are grouped into square tiles; each tile keeps its pixel box,
//      its valid count and a bounding sphere of its back-projected points (query camera).
//   2. Per training pose, moving each sphere into that camera bounds where the tile's points
//      can project (interval arithmetic on x/z, y/z; no bound when the sphere straddles z = 0),
//      which bounds every pixel's displacement from below: a lower bound on the DCRE sum.
//      Coarse tiles first, fine tiles for the poses that survive.
//   3. Poses are visited in the order of an estimate (the tile centres' displacements); each is
//      skipped when its bound exceeds the best sum found so far (with a 1e-7 relative margin,
//      far above the rounding of either sum), otherwise summed with the DCRE kernel
//      (metrics/dcre.h SumClampedPixelDisplacement) stopping once the partial sum exceeds the
//      best: partial sums of non-negative terms only grow, so this is exact too.
// A pose that completes is summed by the same kernel and divided exactly as Dcre() does, so the
// result is bit-identical to the brute force PoseNoveltyBruteForcePx (tested).
#pragma once

#include <cstdint>
#include <span>

#include "metrics/camera.h"
#include "metrics/dcre.h"
#include "metrics/expected.h"
#include "metrics/image.h"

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
  std::int64_t summed = 0;         // reached the pixel kernel
  std::int64_t stopped_early = 0;  // of those, abandoned part way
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
