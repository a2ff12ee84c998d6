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

// Coarse lower bound per training pose into `coarse_bound`; returns the poses in the order of
// their estimate (ties by index), the order in which they are visited.
std::vector<std::size_t> OrderByEstimate(const NoveltyTiles& coarse, const Pose& world_from_cam,
                                         std::span<const Pose> training_world_from_cam,
                                         const Intrinsics& k, double inv_diagonal,
                                         std::vector<double>& coarse_bound) {
  const std::size_t n = training_world_from_cam.size();
  coarse_bound.resize(n);
  std::vector<double> estimate(n);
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
  return order;
}

// The band search's buffers, sized once per query (no allocation per candidate).
struct BandScratch {
  std::vector<double> bound, gain;  // per band: fine lower bound, estimate minus that bound
  std::vector<std::size_t> order;   // the bands with valid pixels
  explicit BandScratch(std::size_t bands) : bound(bands), gain(bands) { order.reserve(bands); }
};

// Fine bound band by band, abandoned as soon as it exceeds `skip_above`.
double FineBoundSum(const NoveltyTiles& fine, const NoveltyBoundSetup& setup, double skip_above,
                    BandScratch& scratch) {
  const std::size_t bands = fine.band_first.size() - 1;
  double total = 0;
  scratch.order.clear();
  for (std::size_t b = 0; b < bands && !(total > skip_above); ++b) {
    const int first = fine.band_first[b], last = fine.band_first[b + 1];
    if (first == last) continue;  // no valid pixel in these rows
    const NoveltyBound bound = BoundTiles(fine, first, last, setup);
    scratch.bound[b] = bound.lower_bound;
    scratch.gain[b] = bound.estimate - bound.lower_bound;
    scratch.order.push_back(b);
    total += bound.lower_bound;
  }
  return total;
}

// Bands summed exactly, the most promising (largest estimate above its bound) first, until the
// total exceeds `skip_above`; the total stays a lower bound of the pose's sum (exact sums of the
// bands done + bounds of the others).
double BandSumsUntil(const DisplacementRows& rows, int band_rows, int height, double total,
                     double skip_above, BandScratch& scratch, std::int64_t& bands_summed) {
  std::sort(scratch.order.begin(), scratch.order.end(),
            [&](std::size_t a, std::size_t b) { return scratch.gain[a] > scratch.gain[b]; });
  for (const std::size_t b : scratch.order) {
    const int row_begin = static_cast<int>(b) * band_rows;
    const double exact = rows.SumNormalized(row_begin, std::min(row_begin + band_rows, height));
    ++bands_summed;
    total += exact - scratch.bound[b];
    if (total > skip_above) break;
  }
  return total;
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
  st.candidates = static_cast<std::int64_t>(training_world_from_cam.size());
  std::vector<double> coarse_bound;
  const std::vector<std::size_t> order = OrderByEstimate(
      coarse, world_from_cam, training_world_from_cam, k, inv_diagonal, coarse_bound);

  BandScratch scratch(fine.band_first.size() - 1);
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
      double total =
          FineBoundSum(fine, MakeNoveltyBoundSetup(relative, k, inv_diagonal), skip_above, scratch);
      if (total > skip_above) {
        ++st.pruned_by_fine_bound;
        continue;
      }
      ++st.summed;
      const DisplacementRows rows(depth_mm, k, relative, options.dcre);
      total = BandSumsUntil(rows, band_rows, depth_mm.height, total, skip_above, scratch,
                            st.bands_summed);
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
