#include "metrics/pose_novelty.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "metrics/pose_novelty_bound.h"
#include "metrics/pose_novelty_rows.h"

namespace rio10 {
namespace {

// Both bound and kernel sums are within ~1e-10 (relative) of the exact sums; a candidate is
// skipped only if its bound beats the best by this much more.
constexpr double kBoundMargin = 1e-7;

Status CheckInputs(DepthView depth_mm, const Intrinsics& intrinsics,
                   std::span<const Pose> training) {
  if (training.empty()) return Error{"pose novelty: no training pose"};
  if (depth_mm.width <= 0 || depth_mm.height <= 0 ||
      depth_mm.pixels.size() != static_cast<std::size_t>(depth_mm.width) * depth_mm.height) {
    return Error{"pose novelty: depth map is empty or its size does not match its pixel count"};
  }
  if (!(intrinsics.fx > 0) || !(intrinsics.fy > 0) || intrinsics.width_px <= 0) {
    return Error{"pose novelty: degenerate intrinsics (fx = " + std::to_string(intrinsics.fx) +
                 ")"};
  }
  return OkStatus();
}

}  // namespace

Expected<double> PoseNoveltyBruteForcePx(DepthView depth_mm, const Intrinsics& intrinsics,
                                         const Pose& world_from_cam,
                                         std::span<const Pose> training_world_from_cam,
                                         const DcreOptions& options) {
  if (auto status = CheckInputs(depth_mm, intrinsics, training_world_from_cam); !status) {
    return status.error();
  }
  const double diagonal_px = std::sqrt(static_cast<double>(depth_mm.width) * depth_mm.width +
                                       static_cast<double>(depth_mm.height) * depth_mm.height);
  double best = std::numeric_limits<double>::infinity();
  for (const Pose& training : training_world_from_cam) {
    auto dcre = Dcre(depth_mm, intrinsics, world_from_cam, training, options);
    if (!dcre) return dcre.error();
    best = std::min(best, *dcre * diagonal_px);
  }
  return best;
}

Expected<double> PoseNoveltyPx(DepthView depth_mm, const Intrinsics& intrinsics,
                               const Pose& world_from_cam,
                               std::span<const Pose> training_world_from_cam,
                               const PoseNoveltyOptions& options, PoseNoveltyStats* stats) {
  if (auto status = CheckInputs(depth_mm, intrinsics, training_world_from_cam); !status) {
    return status.error();
  }
  PoseNoveltyStats local_stats;
  PoseNoveltyStats& st = stats ? *stats : local_stats;
  st = {};
  const Intrinsics k = IntrinsicsForDepth(intrinsics, depth_mm.width, depth_mm.height);
  const double diagonal_px = std::sqrt(static_cast<double>(depth_mm.width) * depth_mm.width +
                                       static_cast<double>(depth_mm.height) * depth_mm.height);
  const double inv_diagonal = 1.0 / diagonal_px;
  NoveltyTiles coarse, fine;
  const int band_rows = std::max(1, options.fine_tile_px);
  MakeNoveltyTiles(depth_mm, band_rows, std::max(1, options.coarse_tile_px / band_rows), &fine,
                   &coarse);
  if (coarse.size() == 0) {
    return Error{"pose novelty: the depth map has no valid pixel (every depth is 0)"};
  }

  const std::size_t n = training_world_from_cam.size();
  st.candidates = static_cast<std::int64_t>(n);
  std::vector<double> coarse_bound(n), estimate(n);
  for (std::size_t j = 0; j < n; ++j) {
    const NoveltyBound b =
        BoundTiles(coarse, 0, coarse.size(),
                   MakeNoveltyBoundSetup(CamHatFromCam(world_from_cam, training_world_from_cam[j]),
                                         k, inv_diagonal));
    coarse_bound[j] = b.lower_bound;
    estimate[j] = b.estimate;
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return estimate[a] != estimate[b] ? estimate[a] < estimate[b] : a < b;
  });

  const std::size_t bands = fine.band_first.size() - 1;
  std::vector<double> band_bound(bands), band_gain(bands);
  std::vector<std::size_t> band_order;
  band_order.reserve(bands);
  double best_sum = std::numeric_limits<double>::infinity();  // normalised sum of the best
  std::int64_t valid_pixels = 0;
  for (const std::size_t j : order) {
    const double skip_above = best_sum * (1 + kBoundMargin);
    if (coarse_bound[j] > skip_above) {
      ++st.pruned_by_coarse_bound;
      continue;
    }
    // Recomputed for the few poses that get here rather than kept for all (the same bits).
    const Eigen::Isometry3d relative = CamHatFromCam(world_from_cam, training_world_from_cam[j]);
    if (std::isfinite(best_sum)) {
      // Fine bound band by band, abandoned as soon as it exceeds the best.
      const NoveltyBoundSetup setup = MakeNoveltyBoundSetup(relative, k, inv_diagonal);
      double total = 0;
      band_order.clear();
      for (std::size_t b = 0; b < bands && !(total > skip_above); ++b) {
        const int first = fine.band_first[b], last = fine.band_first[b + 1];
        if (first == last) continue;  // no valid pixel in these rows
        const NoveltyBound bound = BoundTiles(fine, first, last, setup);
        band_bound[b] = bound.lower_bound;
        band_gain[b] = bound.estimate - bound.lower_bound;
        band_order.push_back(b);
        total += bound.lower_bound;
      }
      if (total > skip_above) {
        ++st.pruned_by_fine_bound;
        continue;
      }
      ++st.summed;
      // Bands summed exactly, the most promising (largest estimate above its bound) first;
      // total stays a lower bound of the pose's sum (exact sums of the bands done + bounds).
      std::sort(band_order.begin(), band_order.end(),
                [&](std::size_t a, std::size_t b) { return band_gain[a] > band_gain[b]; });
      const DisplacementRows rows(depth_mm, k, relative, options.dcre);
      for (const std::size_t b : band_order) {
        const int row_begin = static_cast<int>(b) * band_rows;
        const double exact =
            rows.SumNormalized(row_begin, std::min(row_begin + band_rows, depth_mm.height));
        ++st.bands_summed;
        total += exact - band_bound[b];
        if (total > skip_above) break;
      }
      if (total > skip_above) {
        ++st.stopped_early;
        continue;
      }
    } else {
      ++st.summed;
    }
    // The whole-image kernel, additions in Dcre()'s order. It stops once its partial
    // (normalised) sum exceeds stop/diagonal: ask for a hair above the best so that a pose it
    // stops is strictly worse, whatever the rounding of the px conversion.
    ++st.full_sums;
    const double stop_px = std::isfinite(best_sum) ? best_sum * (1 + 1e-12) * diagonal_px
                                                   : std::numeric_limits<double>::infinity();
    const DisplacementSum sum =
        SumClampedPixelDisplacement(depth_mm, k, relative, options.dcre, stop_px);
    if (sum.stopped_early) {  // worse after all (a near tie within the margin)
      ++st.stopped_early;
      continue;
    }
    valid_pixels = sum.valid_pixels;
    if (sum.sum_normalized < best_sum) {
      best_sum = sum.sum_normalized;
      st.best_index = static_cast<std::int64_t>(j);
    }
  }
  // Exactly Dcre()'s division, then the scale of pose novelty (as the brute force does).
  return best_sum / static_cast<double>(valid_pixels) * diagonal_px;
}

}  // namespace rio10
