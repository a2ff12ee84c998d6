#include "eval/stats/view_context_chains.h"

#include <algorithm>
#include <cmath>

#include <emmintrin.h>

#include "metrics/base/simd.h"

namespace rio10::view_context {
namespace {

// p_mid lies in the triangle (0, a, b) (all three in one plane through the origin, p_mid's ray
// between those of a and b): on the origin's side of the segment a-b or on it, to 1e-12
// relative (so that the collinear points of a flat surface go too; what that can move is far
// below Qhull's own precision). This is the rule's definition, on the back-projected points;
// the chains below decide nearly all steps from a 2D form of it (next) and call it for the rest.
bool InsideCentreTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& p_mid,
                          const Eigen::Vector3d& b) {
  const Eigen::Vector3d n = a.cross(b);  // origin side: (b - a) x (0 - a) = a x b
  const Eigen::Vector3d ab = b - a, am = p_mid - a;
  const double side = ab.cross(am).dot(n);
  return side >= -1e-12 * ab.norm() * am.norm() * n.norm();
}

// The points of image row `row` are back-projections (X, Y, Z) with Y = t Z to rounding,
// t = (row - cy) / fy: they lie (to rounding) in the plane u e + Z w, e = (1, 0, 0),
// w = (0, t, 1); those of a column likewise with u = Y, e = (0, 1, 0), w = ((col - cx) / fx, 0, 1).
// With D(p, q) = p.u q.Z - p.Z q.u (the 2D cross product), a x b = D(a, b) (e x w) and
// |e x w|^2 = g = 1 + t^2, so the side of InsideCentreTriangle is D(b - a, m - a) D(a, b) g.
//
// Margin, with u = 2^-53, P >= the points' norms, A >= |ab|, M >= |am|, N >= |a x b| (all from
// the 2D values, rounding included): the 3D side differs from the 2D one by at most 6.1u (P (A +
// M) N + A M P^2) (Y is t Z only to 3 roundings), 13u A M P^2 (the 3D arithmetic) and (8.1 +
// 6.1 sqrt(g)) u A M P^2 (the 2D arithmetic); the tolerance is at most 1.0001e-12 A M (N +
// 3.5u P^2). The band, with A M <= (A + M)^2 / 4 and N <= sqrt(g) P^2 (compared with the 2D
// side without its factor g, so divided by g below), is
// (A + M) P^2 ((A + M) (1.1e-11 sqrt(g) + 1e-13 (1 + sqrt(g))) / 4 + 1.1e-13 P sqrt(g)),
// 10x or more each of these, so a 2D side above it proves "inside", one below minus it
// "outside"; in between the definition decides, on the back-projected points (recomputed:
// BackProject is deterministic). Both walks evaluate the 2D side and the band with the same
// operations in the same order (lane by lane), so they decide alike.

// A chain's walk as pointers (held in registers, not reloaded from the Chain): the next
// point, the end, and the slot above the stack's top.
struct Walk {
  const LinePoint* next;
  const LinePoint* end;
  LinePoint* above_top;
  LinePoint* two_kept;  // above_top >= two_kept: at least two kept
};

// Two chains' steps at once, one per SSE2 lane (the same operations as one chain's, lane by
// lane). Returns whether either chain was still running.
bool StepPair(Walk* w, const Chain* chains, __m128d band_length, __m128d band_norm,
              const LineGeometry& geometry, std::size_t& steps, std::size_t& exact) {
  static const LinePoint kIdle[1] = {};
  const bool active[2] = {w[0].next != w[0].end, w[1].next != w[1].end};
  if (!(active[0] | active[1])) return false;
  bool two[2];
  const LinePoint *a[2], *m[2], *b[2];
  for (int i = 0; i < 2; ++i) {
    two[i] = active[i] & (w[i].above_top >= w[i].two_kept);
    b[i] = active[i] ? w[i].next : kIdle;
    a[i] = two[i] ? w[i].above_top - 2 : b[i];
    m[i] = two[i] ? w[i].above_top - 1 : b[i];
  }
  const auto load = [](const LinePoint* const q[2], __m128d& u, __m128d& z, __m128d& z_scaled,
                       __m128d& r) {
    const __m128d q0 = _mm_loadu_pd(&q[0]->u), q1 = _mm_loadu_pd(&q[1]->u);
    u = _mm_unpacklo_pd(q0, q1);
    z = _mm_unpackhi_pd(q0, q1);
    z_scaled = _mm_loadh_pd(_mm_load_sd(&q[0]->z_scaled), &q[1]->z_scaled);
    r = _mm_loadh_pd(_mm_load_sd(&q[0]->r), &q[1]->r);
  };
  __m128d ua, za, sa, ra, um, zm, sm, rm, ub, zb, sb, rb;
  load(a, ua, za, sa, ra);
  load(m, um, zm, sm, rm);
  load(b, ub, zb, sb, rb);
  const __m128d sign = _mm_set1_pd(-0.0);
  const __m128d dum = _mm_sub_pd(um, ua), dzm = _mm_sub_pd(zm, za);
  const __m128d dub = _mm_sub_pd(ub, ua), dzb = _mm_sub_pd(zb, za);
  const __m128d side = _mm_mul_pd(_mm_sub_pd(_mm_mul_pd(dub, dzm), _mm_mul_pd(dzb, dum)),
                                  _mm_sub_pd(_mm_mul_pd(ua, zb), _mm_mul_pd(za, ub)));
  const __m128d p = _mm_max_pd(_mm_max_pd(ra, rm), rb);
  // |ab| + |am| <= |du_b| + |du_m| + sqrt(g) (|dz_b| + |dz_m|) (to rounding, in the band's slack)
  const __m128d length = _mm_add_pd(
      _mm_add_pd(_mm_andnot_pd(sign, dub), _mm_andnot_pd(sign, dum)),
      _mm_add_pd(_mm_andnot_pd(sign, _mm_sub_pd(sb, sa)), _mm_andnot_pd(sign, _mm_sub_pd(sm, sa))));
  const __m128d band =
      _mm_mul_pd(_mm_mul_pd(length, _mm_mul_pd(p, p)),
                 _mm_add_pd(_mm_mul_pd(length, band_length), _mm_mul_pd(p, band_norm)));
  // Equal depths: a row's (column's) Y (X) is then the same too, so the 3D side is exactly 0.
  const __m128d flat = _mm_and_pd(_mm_cmpeq_pd(za, zm), _mm_cmpeq_pd(zm, zb));
  const __m128d in = _mm_or_pd(_mm_cmpgt_pd(side, band), flat);
  const __m128d out = _mm_cmplt_pd(side, _mm_xor_pd(band, sign));
  const int inside_bits = _mm_movemask_pd(in), sure_bits = _mm_movemask_pd(_mm_or_pd(in, out));
  for (int i = 0; i < 2; ++i) {
    if (!active[i]) continue;
    bool inside = (inside_bits >> i) & 1;
    steps += two[i];
    if (two[i] & !((sure_bits >> i) & 1)) {
      ++exact;
      inside = ExactInside(geometry, chains[i], *a[i], *m[i], *b[i]);
    }
    const std::ptrdiff_t pop = two[i] & inside;  // arithmetic, not a branch on the decision
    *w[i].above_top = *b[i];
    w[i].above_top += 1 - 2 * pop;
    w[i].next += 1 - pop;
  }
  return true;
}

}  // namespace

void Chain::Start(int line_index, double t) {
  line = line_index;
  const double g = 1 + t * t;
  sqrt_g = std::sqrt(g);
  band_length = (1.1e-11 * sqrt_g + 1e-13 * (1 + sqrt_g)) / (4 * g);
  band_norm = 1.1e-13 / sqrt_g;
  count = size = 0;
}

void ChainBuffers::Reserve(std::size_t points_per_line) {
  chains.resize(kChainsAtOnce);
  if (points_per_line > stride) {
    stride = points_per_line;
    points.assign(kChainsAtOnce * stride + 1, LinePoint{});
    stack.assign(kChainsAtOnce * (stride + 1), 0);
  }
  for (std::size_t k = 0; k < kChainsAtOnce; ++k) {
    chains[k].points = points.data() + k * stride;
    if (chains[k].kept.size() < stride + 1) chains[k].kept.resize(stride + 1);
  }
}

bool ExactInside(const LineGeometry& geometry, const Chain& chain, const LinePoint& a,
                 const LinePoint& m, const LinePoint& b) {
  const auto back_project = [&](const LinePoint& q) {
    const int col = geometry.rows ? q.along : chain.line;
    const int row = geometry.rows ? chain.line : q.along;
    return geometry.k.BackProject(col, row, geometry.depth_mm.at(col, row) / 1000.0);
  };
  return InsideCentreTriangle(back_project(a), back_project(m), back_project(b));
}

// Several independent chains interleaved (two per SIMD register), without a branch on the
// decision, keep the core busy while one waits for its arithmetic.
void RunChainsTwoLanes(ChainBuffers& buffers, std::size_t count, const LineGeometry& geometry,
                       ChainCounters& counters) {
  Chain* chains = buffers.chains.data();
  Walk walks[kChainsAtOnce];
  double band_length[kChainsAtOnce], band_norm[kChainsAtOnce];
  for (std::size_t k = 0; k < kChainsAtOnce; ++k) {
    Chain& c = chains[std::min(k, count - 1)];  // beyond count: an idle walk
    walks[k] = {c.points, c.points + (k < count ? c.count : 0), c.kept.data(), c.kept.data() + 2};
    band_length[k] = c.band_length;
    band_norm[k] = c.band_norm;
  }
  __m128d pair_length[kChainsAtOnce / 2], pair_norm[kChainsAtOnce / 2];
  for (std::size_t j = 0; j < kChainsAtOnce / 2; ++j) {
    pair_length[j] = _mm_loadu_pd(band_length + 2 * j);
    pair_norm[j] = _mm_loadu_pd(band_norm + 2 * j);
  }
  std::size_t steps = 0, exact = 0;
  bool running = true;
  while (running) {
    running = false;
    for (std::size_t j = 0; j < kChainsAtOnce / 2; ++j) {
      running |= StepPair(walks + 2 * j, chains + std::min(2 * j, count - 1), pair_length[j],
                          pair_norm[j], geometry, steps, exact);
    }
  }
  for (std::size_t k = 0; k < count; ++k) {
    chains[k].size = static_cast<std::uint32_t>(walks[k].above_top - chains[k].kept.data());
  }
  counters.steps += steps;
  counters.exact += exact;
}

bool HaveAvx512Chains() { return DetectSimdWidth() == SimdWidth::kAvx512; }

}  // namespace rio10::view_context
