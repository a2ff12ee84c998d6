#include "metrics/pose_novelty.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace rio10 {
namespace {

// A square block of the query's valid pixels: everything the bound needs.
struct Tile {
  double centre[3];       // bounding-sphere centre, query camera, metres
  double radius_m;        // inflated against rounding
  double col_lo, col_hi;  // pixel box of its valid pixels (inclusive)
  double row_lo, row_hi;
  double count;  // valid pixels
};

// Axis-aligned box of a tile's points and its pixel box, before it becomes a Tile.
struct TileBox {
  double lo[3], hi[3];
  int col_lo, col_hi, row_lo, row_hi;
  double count = 0;
};

Tile ToTile(const TileBox& box) {
  Tile tile{};
  double r2 = 0;
  for (int a = 0; a < 3; ++a) {
    tile.centre[a] = 0.5 * (box.lo[a] + box.hi[a]);
    const double half = 0.5 * (box.hi[a] - box.lo[a]);
    r2 += half * half;
  }
  // The box's half diagonal bounds every point's distance from the centre.
  tile.radius_m = std::sqrt(r2) * (1 + 1e-9) + 1e-9;
  tile.col_lo = box.col_lo;
  tile.col_hi = box.col_hi;
  tile.row_lo = box.row_lo;
  tile.row_hi = box.row_hi;
  tile.count = box.count;
  return tile;
}

void Merge(TileBox& into, const TileBox& box) {
  if (box.count == 0) return;
  if (into.count == 0) {
    into = box;
    return;
  }
  for (int a = 0; a < 3; ++a) {
    into.lo[a] = std::min(into.lo[a], box.lo[a]);
    into.hi[a] = std::max(into.hi[a], box.hi[a]);
  }
  into.col_lo = std::min(into.col_lo, box.col_lo);
  into.col_hi = std::max(into.col_hi, box.col_hi);
  into.row_lo = std::min(into.row_lo, box.row_lo);
  into.row_hi = std::max(into.row_hi, box.row_hi);
  into.count += box.count;
}

// Fine tiles of fine_px from one pass over the pixels; coarse tiles of factor x factor fine
// tiles by merging their boxes.
void MakeTiles(DepthView depth_mm, const Intrinsics& k, int fine_px, int factor,
               std::vector<Tile>* fine, std::vector<Tile>* coarse) {
  const int tiles_x = (depth_mm.width + fine_px - 1) / fine_px;
  const int tiles_y = (depth_mm.height + fine_px - 1) / fine_px;
  std::vector<TileBox> boxes(static_cast<std::size_t>(tiles_x) * tiles_y);
  for (int row = 0; row < depth_mm.height; ++row) {
    const double y_per_m = (row - k.cy) / k.fy;
    TileBox* box_row = &boxes[static_cast<std::size_t>(row / fine_px) * tiles_x];
    for (int col = 0; col < depth_mm.width; ++col) {
      const std::uint16_t raw = depth_mm.at(col, row);
      if (raw == 0) continue;
      const double d = raw * 0.001;
      const double p[3] = {d * ((col - k.cx) / k.fx), d * y_per_m, d};
      TileBox& box = box_row[col / fine_px];
      if (box.count == 0) {
        for (int a = 0; a < 3; ++a) box.lo[a] = box.hi[a] = p[a];
        box.col_lo = box.col_hi = col;
        box.row_lo = box.row_hi = row;
      } else {
        for (int a = 0; a < 3; ++a) {
          box.lo[a] = std::min(box.lo[a], p[a]);
          box.hi[a] = std::max(box.hi[a], p[a]);
        }
        box.col_lo = std::min(box.col_lo, col);
        box.col_hi = std::max(box.col_hi, col);
        box.row_hi = row;
      }
      box.count += 1;
    }
  }
  const int coarse_x = (tiles_x + factor - 1) / factor, coarse_y = (tiles_y + factor - 1) / factor;
  std::vector<TileBox> merged(static_cast<std::size_t>(coarse_x) * coarse_y);
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const TileBox& box = boxes[static_cast<std::size_t>(ty) * tiles_x + tx];
      if (box.count == 0) continue;
      fine->push_back(ToTile(box));
      Merge(merged[static_cast<std::size_t>(ty / factor) * coarse_x + tx / factor], box);
    }
  }
  for (const TileBox& box : merged) {
    if (box.count > 0) coarse->push_back(ToTile(box));
  }
}

// Interval of a / b for a in [a_lo, a_hi], b in [b_lo, b_hi] not containing 0: the extremes
// are at the corners (a / b is monotone in a and in b when b keeps its sign).
inline void DivideIntervals(double a_lo, double a_hi, double b_lo, double b_hi, double* lo,
                            double* hi) {
  const double q0 = a_lo / b_lo, q1 = a_lo / b_hi, q2 = a_hi / b_lo, q3 = a_hi / b_hi;
  *lo = std::min(std::min(q0, q1), std::min(q2, q3));
  *hi = std::max(std::max(q0, q1), std::max(q2, q3));
}

struct BoundAndEstimate {
  double lower_bound = 0;  // lower bound of the DCRE sum of e (normalised), before margin
  double estimate = 0;     // the tile centres' e, weighted by count (for ordering only)
};

// Lower bound (and estimate) of sum_i e_i for one relative pose over a tiling; stops adding
// once the bound exceeds stop_above (the result is then still a valid lower bound).
BoundAndEstimate Bound(const std::vector<Tile>& tiles, const Eigen::Isometry3d& cam_hat_from_cam,
                       const Intrinsics& k, double inv_diagonal, double stop_above,
                       bool with_estimate) {
  const Eigen::Matrix3d& r = cam_hat_from_cam.linear();
  const Eigen::Vector3d& t = cam_hat_from_cam.translation();
  BoundAndEstimate out;
  for (const Tile& tile : tiles) {
    const double x =
        r(0, 0) * tile.centre[0] + r(0, 1) * tile.centre[1] + r(0, 2) * tile.centre[2] + t.x();
    const double y =
        r(1, 0) * tile.centre[0] + r(1, 1) * tile.centre[1] + r(1, 2) * tile.centre[2] + t.y();
    const double z =
        r(2, 0) * tile.centre[0] + r(2, 1) * tile.centre[1] + r(2, 2) * tile.centre[2] + t.z();
    // Rounding of the transform above is covered by the radius inflation's absolute part.
    const double rad = tile.radius_m + 1e-9 * (std::fabs(x) + std::fabs(y) + std::fabs(z));
    if (with_estimate) {
      const double du = k.fx * x / z + k.cx - 0.5 * (tile.col_lo + tile.col_hi);
      const double dv = k.fy * y / z + k.cy - 0.5 * (tile.row_lo + tile.row_hi);
      const double e = std::sqrt(du * du + dv * dv) * inv_diagonal;
      out.estimate += tile.count * (e < 1.0 ? e : 1.0);
    }
    const double z_lo = z - rad, z_hi = z + rad;
    if (!(z_lo > 0 || z_hi < 0)) continue;  // may cross the camera plane: no bound
    double qx_lo, qx_hi, qy_lo, qy_hi;
    DivideIntervals(x - rad, x + rad, z_lo, z_hi, &qx_lo, &qx_hi);
    DivideIntervals(y - rad, y + rad, z_lo, z_hi, &qy_lo, &qy_hi);
    const double u_lo = k.fx * qx_lo + k.cx, u_hi = k.fx * qx_hi + k.cx;
    const double v_lo = k.fy * qy_lo + k.cy, v_hi = k.fy * qy_hi + k.cy;
    const double gap_u = std::max({0.0, u_lo - tile.col_hi, tile.col_lo - u_hi});
    const double gap_v = std::max({0.0, v_lo - tile.row_hi, tile.row_lo - v_hi});
    const double e = std::sqrt(gap_u * gap_u + gap_v * gap_v) * inv_diagonal;
    if (!(e > 0)) continue;  // also NaN
    out.lower_bound += tile.count * (e < 1.0 ? e : 1.0);
    if (!with_estimate && out.lower_bound > stop_above) return out;
  }
  return out;
}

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
  std::vector<Tile> coarse, fine;
  const int fine_px = std::max(1, options.fine_tile_px);
  MakeTiles(depth_mm, k, fine_px, std::max(1, options.coarse_tile_px / fine_px), &fine, &coarse);
  if (coarse.empty()) {
    return Error{"pose novelty: the depth map has no valid pixel (every depth is 0)"};
  }

  const std::size_t n = training_world_from_cam.size();
  st.candidates = static_cast<std::int64_t>(n);
  std::vector<Eigen::Isometry3d> relative(n);
  std::vector<double> coarse_bound(n), estimate(n);
  for (std::size_t j = 0; j < n; ++j) {
    relative[j] = CamHatFromCam(world_from_cam, training_world_from_cam[j]);
    const BoundAndEstimate b =
        Bound(coarse, relative[j], k, inv_diagonal, std::numeric_limits<double>::infinity(),
              /*with_estimate=*/true);
    coarse_bound[j] = b.lower_bound;
    estimate[j] = b.estimate;
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return estimate[a] != estimate[b] ? estimate[a] < estimate[b] : a < b;
  });

  double best_sum = std::numeric_limits<double>::infinity();  // normalised sum of the best
  std::int64_t valid_pixels = 0;
  for (const std::size_t j : order) {
    const double skip_above = best_sum * (1 + kBoundMargin);
    if (coarse_bound[j] > skip_above) {
      ++st.pruned_by_coarse_bound;
      continue;
    }
    if (std::isfinite(best_sum) &&
        Bound(fine, relative[j], k, inv_diagonal, skip_above, false).lower_bound > skip_above) {
      ++st.pruned_by_fine_bound;
      continue;
    }
    ++st.summed;
    // The kernel stops once its partial (normalised) sum exceeds stop/diagonal: ask for a hair
    // above the best so that a pose it stops is strictly worse, whatever the rounding of the
    // px conversion.
    const double stop_px = std::isfinite(best_sum) ? best_sum * (1 + 1e-12) * diagonal_px
                                                   : std::numeric_limits<double>::infinity();
    const DisplacementSum sum =
        SumClampedPixelDisplacement(depth_mm, k, relative[j], options.dcre, stop_px);
    if (sum.stopped_early) {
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
