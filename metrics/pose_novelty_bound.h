// Lower bounds of the DCRE sum of one query depth map against many training poses, for the
// pruned pose novelty search (metrics/pose_novelty.h, which explains how they are used).
//
// The query's valid pixels are grouped into square tiles; a tile keeps the box of its pixels in
// q = (col, row, w), w = 1 / d the inverse depth (1/m). For a relative pose cam_hat_from_cam =
// (R, t) the point seen at q lies at d * (A, C, B)(q) in the estimated camera, with
// A = R.row(0) . ((col - cx) / fx, (row - cy) / fy, 1) + t.x w (C with row 1 and t.y, B with
// row 2 and t.z): all three affine in q. Its displacement is
//   du = (fx A + (cx - col) B) / B,  dv = (fy C + (cy - row) B) / B.
// With col = c0 + dc, row = r0 + dr, w = w0 + dw and B = B0 + beta over the box (|beta| <=
// B_half, exact for an affine B), the numerator of du is
//   N_u0 + dc (fx a_col + (cx - c0) b_col - B0) + dr (fx a_row + (cx - c0) b_row)
//        + dw (fx a_w + (cx - c0) b_w) - dc beta,
// affine up to the last term, |dc beta| <= col_half B_half: its range over the box is exact up
// to that small term (likewise dv with rows). When B keeps its sign over the box,
// |(du, dv)| >= (distance of the (N_u, N_v) box from 0) / max |B| for every pixel of the tile,
// and e = min(|(du, dv)| / diagonal, 1) is bounded below by the same expression. A tolerance
// of 1e-10 of the terms' magnitudes covers the rounding of this arithmetic and of the kernel's.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

#include "metrics/camera.h"
#include "metrics/base/image.h"

namespace rio10 {

// Tiles as a structure of arrays (mid point and half width of the box in col, row, w; valid
// pixel count). Padded with empty tiles (count 0) to a multiple of 8 per band; fine tiles are
// stored band by band (a band = one row of fine tiles), band_first[b] .. band_first[b + 1].
struct NoveltyTiles {
  std::vector<double> col_mid, row_mid, w_mid, col_half, row_half, w_half, count;
  std::vector<int> band_first;
  std::size_t size() const { return count.size(); }
};

// Fine tiles of fine_px x fine_px pixels from one pass over the depth map (mm, 0 = none) and
// coarse tiles of factor x factor fine tiles (no band structure).
void MakeNoveltyTiles(DepthView depth_mm, int fine_px, int factor, NoveltyTiles* fine,
                      NoveltyTiles* coarse);

// One relative pose as the bound needs it: A = a_col col + a_row row + a_w w + a_1 (c_ for C,
// b_ for B), and the intrinsics (for the depth map's size) and 1 / diagonal.
struct NoveltyBoundSetup {
  double a_col, a_row, a_w, a_1;
  double c_col, c_row, c_w, c_1;
  double b_col, b_row, b_w, b_1;
  double fx, fy, cx, cy, inv_diagonal;
};
NoveltyBoundSetup MakeNoveltyBoundSetup(const Eigen::Isometry3d& cam_hat_from_cam,
                                        const Intrinsics& intrinsics, double inv_diagonal);

struct NoveltyBound {
  double lower_bound = 0;  // of the sum of e (normalised) over the tiles' pixels
  double estimate = 0;     // the tile centres' e, weighted by count (for ordering only)
};

// Tiles [begin, end), begin and end multiples of 8. AVX-512 or AVX2 when the CPU has them
// (pose_novelty_internal::LimitSimdForTesting caps the width, as for the row kernel).
NoveltyBound BoundTiles(const NoveltyTiles& tiles, std::size_t begin, std::size_t end,
                        const NoveltyBoundSetup& setup);

}  // namespace rio10
