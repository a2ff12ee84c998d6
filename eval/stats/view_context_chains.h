// Internal to eval/stats/view_context*.cc: the prefilter's walk of image rows and columns
// (view_context.h), in two forms that make the same decisions: two chains per SSE2 register
// (view_context_chains.cc, every x86-64 CPU) and eight per AVX-512 register
// (view_context_chains_avx512.cc).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "metrics/base/image.h"
#include "metrics/camera.h"

namespace rio10::view_context {

// A point of a line (an image row or column): its in-plane coordinates (u, z), a bound of its
// norm (r = |u| + sqrt(g) z >= |p|) and its pixel index along the line (the column of a row's
// point, the row of a column's).
struct LinePoint {
  double u = 0, z = 0, z_scaled = 0, r = 0;  // z_scaled = sqrt(g) z
  int along = 0;
};

// One line being walked: its valid pixels in order and the stack of kept points.
struct Chain {
  LinePoint* points = nullptr;  // [0, count): a slice of ChainBuffers::points
  std::vector<LinePoint> kept;  // kept[0, size); one slot more for the branch-free push
  std::uint32_t count = 0, size = 0;
  int line = 0;  // the row (of a row chain) or column
  double sqrt_g = 1;
  double band_length = 0, band_norm = 0;  // the band's constants (view_context_chains.cc)

  // `t`: w's component off the line's axis, (row - cy) / fy for a row.
  void Start(int line_index, double t);
  void Add(int index, double u_m, double z_m) {
    const double z_scaled = sqrt_g * z_m;
    points[count++] = {u_m, z_m, z_scaled, std::abs(u_m) + z_scaled, index};
  }
};

constexpr std::size_t kChainsAtOnce = 8;  // lines walked together

// kChainsAtOnce chains whose points lie in one buffer, `stride` apart (what the AVX-512 walk
// gathers from).
struct ChainBuffers {
  std::vector<Chain> chains;
  std::vector<LinePoint> points;  // kChainsAtOnce * stride, and one more
  std::vector<std::int32_t> stack;
  std::size_t stride = 0;

  // Room for lines of up to `points_per_line` points.
  void Reserve(std::size_t points_per_line);
};

struct ChainCounters {
  std::size_t steps = 0;  // inside tests made
  std::size_t exact = 0;  // of which decided by the 3D definition (within the margin)
};

// Where a chain's points come from, for the tests the 3D definition decides: row chains (a
// point's `along` is its column) or column chains, of `depth_mm` with intrinsics `k`.
struct LineGeometry {
  DepthView depth_mm;
  Intrinsics k;
  bool rows = true;
};

// The prefilter's rule on the back-projected points of a, m, b of `chain`: m lies in the
// triangle (centre, a, b), to the tolerance.
bool ExactInside(const LineGeometry& geometry, const Chain& chain, const LinePoint& a,
                 const LinePoint& m, const LinePoint& b);

// Runs chains[0, count) (count <= kChainsAtOnce) to their ends: a step pops the top when it
// lies in the triangle (centre, the one below it, the next point), else pushes the next
// point, the decision sequence of "for each point: pop while inside, then push". Afterwards
// chains[i].kept[0, size) holds the points that may be hull vertices.
void RunChainsTwoLanes(ChainBuffers& buffers, std::size_t count, const LineGeometry& geometry,
                       ChainCounters& counters);
// The same decisions, eight chains in AVX-512 lanes; needs HaveAvx512Chains().
void RunChainsAvx512(ChainBuffers& buffers, std::size_t count, const LineGeometry& geometry,
                     ChainCounters& counters);
bool HaveAvx512Chains();

}  // namespace rio10::view_context
