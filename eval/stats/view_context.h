// Context of stats.txt (docs/METRICS.md): the volume in m^3 of the convex hull of the frame's
// rendered depth back-projected to 3D plus the camera centre (how much of the scene the view
// covers). The hull is Qhull's (libqhull_r).
#pragma once

#include <cstddef>

#include "metrics/base/expected.h"
#include "metrics/base/image.h"
#include "metrics/camera.h"

namespace rio10 {

// How the prefilter walks its lines: eight at once in AVX-512 lanes where the CPU has them,
// else two per SSE2 register (kTwoLanes forces that walk; both make the same decisions).
enum class ChainWalk { kWidest, kTwoLanes };

struct ViewContextOptions {
  // Discard, before Qhull, points proven not to be hull vertices (below). Off: every valid
  // pixel goes to Qhull (the reference; same volume to rounding, slower).
  bool prefilter = true;
  ChainWalk walk = ChainWalk::kWidest;
};

struct ViewContextResult {
  double volume_m3 = 0;
  std::size_t points = 0;      // valid pixels + the camera centre
  std::size_t hull_input = 0;  // points passed to Qhull after the prefilter
  // The prefilter's inside tests, and of those the ones too close to the tolerance for the 2D
  // form, decided by the 3D definition.
  std::size_t side_tests = 0;
  std::size_t exact_side_tests = 0;
};

// `depth_mm` W x H (0 = none); `intrinsics` the sequence's, scaled to the depth map's width as
// DCRE does (metrics/dcre.h IntrinsicsForDepth). Pixel (col, row) back-projects with integer
// coordinates (metrics/camera.h). Volume 0 when the points are degenerate (fewer than 4, or
// all coplanar with the camera centre, e.g. a single row of valid pixels): Qhull's "singular
// input" answer. Error for a depth map whose size does not match its pixels, degenerate
// intrinsics, or another Qhull failure (its message quoted).
//
// Prefilter (exact): the rays of one image row all lie in one plane through the camera centre,
// and so do the rays of one column. Walking a row in column order, a point that lies inside the
// triangle (centre, previous kept point, next point) is a convex combination of other points,
// so it is not a hull vertex and dropping it leaves the hull unchanged (a Graham-style pass
// from the centre; points on the segment to 1e-12 relative count as inside). The same
// pass then runs over the columns of what is left. Qhull computes the hull of the rest.
// Each test is decided from the points' 2D coordinates in their row's (column's) plane when a
// proven error bound puts it clear of the tolerance, else by the 3D formula on the
// back-projected points, so the decisions are those of the 3D rule (side_tests counts them,
// exact_side_tests the ones the 3D formula made).
Expected<ViewContextResult> ViewContext(DepthView depth_mm, const Intrinsics& intrinsics,
                                        const ViewContextOptions& options = {});

}  // namespace rio10
