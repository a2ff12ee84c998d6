#include "eval/stats/view_context.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "metrics/dcre.h"

#include <emmintrin.h>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace rio10 {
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
// BackProject is deterministic).

// A point of a line (an image row or column): its in-plane coordinates (u, z), a bound of its
// norm (r = |u| + sqrt(g) z >= |p|) and its pixel index along the line (the column of a row's
// point, the row of a column's).
struct LinePoint {
  double u = 0, z = 0, z_scaled = 0, r = 0;  // z_scaled = sqrt(g) z
  int along = 0;
};

// One line being walked: its valid pixels in order and the chain's stack of kept points.
struct Chain {
  std::vector<LinePoint> points;
  std::vector<LinePoint> kept;  // kept[0, size); one slot more for the branch-free push
  std::uint32_t count = 0, size = 0, next = 0;
  int line = 0;  // the row (of a row chain) or column
  double sqrt_g = 1;
  double band_length = 0, band_norm = 0;  // the band's constants (above), divided by g

  void Reserve(std::size_t size_points) {
    points.resize(size_points);
    kept.resize(size_points + 1);
  }
  // `t`: w's component off the line's axis, (row - cy) / fy for a row.
  void Start(int line_index, double t) {
    line = line_index;
    const double g = 1 + t * t;
    sqrt_g = std::sqrt(g);
    band_length = (1.1e-11 * sqrt_g + 1e-13 * (1 + sqrt_g)) / (4 * g);
    band_norm = 1.1e-13 / sqrt_g;
    count = size = next = 0;
  }
  void Add(int index, double u_m, double z_m) {
    const double z_scaled = sqrt_g * z_m;
    points[count++] = {u_m, z_m, z_scaled, std::abs(u_m) + z_scaled, index};
  }
};

constexpr std::size_t kChainsAtOnce = 8;  // even: two per SIMD register

struct ChainCounters {
  std::size_t steps = 0;  // inside tests made
  std::size_t exact = 0;  // of which decided by InsideCentreTriangle (within the margin)
};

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
template <typename BackProjectFn>
bool StepPair(Walk* w, const Chain* chains, __m128d band_length, __m128d band_norm,
              const BackProjectFn& back_project, std::size_t& steps, std::size_t& exact) {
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
      inside = InsideCentreTriangle(back_project(chains[i], *a[i]), back_project(chains[i], *m[i]),
                                    back_project(chains[i], *b[i]));
    }
    const std::ptrdiff_t pop = two[i] & inside;  // arithmetic, not a branch on the decision
    *w[i].above_top = *b[i];
    w[i].above_top += 1 - 2 * pop;
    w[i].next += 1 - pop;
  }
  return true;
}

// Runs the chains to the end, one step of each in turn: a step pops the top when it lies in the
// triangle (centre, the one below it, the next point), else pushes the next point, which is the
// decision sequence of "for each point: pop while inside, then push". Several independent
// chains interleaved (two per SIMD register), without a branch on the decision, keep the core
// busy while one waits for its arithmetic. kept[0, size) holds the points that may be hull
// vertices. `back_project(chain, point)` gives a point's 3D coordinates, for the steps in the
// margin.
template <typename BackProjectFn>
void RunChains(Chain* chains, std::size_t count, const BackProjectFn& back_project,
               ChainCounters& counters) {
  Walk walks[kChainsAtOnce];
  double band_length[kChainsAtOnce], band_norm[kChainsAtOnce];
  for (std::size_t k = 0; k < kChainsAtOnce; ++k) {
    Chain& c = chains[std::min(k, count - 1)];  // beyond count: an idle walk
    walks[k] = {c.points.data(), c.points.data() + (k < count ? c.count : 0), c.kept.data(),
                c.kept.data() + 2};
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
                          pair_norm[j], back_project, steps, exact);
    }
  }
  for (std::size_t k = 0; k < count; ++k) {
    chains[k].size = static_cast<std::uint32_t>(walks[k].above_top - chains[k].kept.data());
  }
  counters.steps += steps;
  counters.exact += exact;
}

// Chain c's points from one depth row: those of k.BackProject(col, row, raw / 1000.0), X and Z,
// two pixels per SSE2 register (the same IEEE operations in each lane).
void AddRow(const std::uint16_t* raw_mm, int width, const Intrinsics& k, Chain& c) {
  const __m128d thousand = _mm_set1_pd(1000.0), cx = _mm_set1_pd(k.cx), fx = _mm_set1_pd(k.fx);
  int col = 0;
  for (; col + 1 < width; col += 2) {
    if ((raw_mm[col] | raw_mm[col + 1]) == 0) continue;
    const __m128d z = _mm_div_pd(_mm_set_pd(raw_mm[col + 1], raw_mm[col]), thousand);
    const __m128d x = _mm_div_pd(_mm_mul_pd(z, _mm_sub_pd(_mm_set_pd(col + 1, col), cx)), fx);
    double xs[2], zs[2];
    _mm_storeu_pd(xs, x);
    _mm_storeu_pd(zs, z);
    if (raw_mm[col] != 0) c.Add(col, xs[0], zs[0]);
    if (raw_mm[col + 1] != 0) c.Add(col + 1, xs[1], zs[1]);
  }
  for (; col < width; ++col) {
    if (raw_mm[col] == 0) continue;
    const Eigen::Vector3d p = k.BackProject(col, 0, raw_mm[col] / 1000.0);
    c.Add(col, p.x(), p.z());
  }
}

// The prefilter's buffers.
struct Scratch {
  std::vector<Chain> chains;
  std::vector<std::uint32_t> column_size, kept_cols, kept_rows, by_column, fill;
};

// Qhull's volume of the hull of `coords` (x y z triples). Singular input -> 0.
Expected<double> QhullVolume(std::vector<double>& coords) {
  const int n = static_cast<int>(coords.size() / 3);
  if (n < 4) return 0.0;
  char* message = nullptr;
  std::size_t message_size = 0;
  FILE* errfile = open_memstream(&message, &message_size);
  qhT qh_storage;
  qhT* qh = &qh_storage;
  QHULL_LIB_CHECK
  qh_zero(qh, errfile);
  char options[] = "qhull Qt";
  const int exitcode = qh_new_qhull(qh, 3, n, coords.data(), False, options, nullptr, errfile);
  double volume = 0;
  if (exitcode == qh_ERRnone) {
    qh_getarea(qh, qh->facet_list);
    volume = qh->totvol;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  std::fclose(errfile);
  const std::string text = message ? std::string(message, message_size) : std::string();
  std::free(message);
  if (exitcode == qh_ERRnone) return volume;
  if (exitcode == qh_ERRsingular || exitcode == qh_ERRinput) return 0.0;  // flat or too few
  return Error{"Context: Qhull failed (exit " + std::to_string(exitcode) +
               "): " + text.substr(0, 300)};
}

}  // namespace

Expected<ViewContextResult> ViewContext(DepthView depth_mm, const Intrinsics& intrinsics,
                                        const ViewContextOptions& options) {
  if (depth_mm.width < 0 || depth_mm.height < 0 ||
      depth_mm.pixels.size() != static_cast<std::size_t>(depth_mm.width) * depth_mm.height) {
    return Error{"Context: depth map size does not match its pixel count"};
  }
  if (!(intrinsics.fx > 0) || !(intrinsics.fy > 0) || intrinsics.width_px <= 0) {
    return Error{"Context: degenerate intrinsics (fx = " + std::to_string(intrinsics.fx) + ")"};
  }
  const Intrinsics k = IntrinsicsForDepth(intrinsics, depth_mm.width, depth_mm.height);
  const std::size_t width = static_cast<std::size_t>(depth_mm.width);
  std::vector<double> coords;  // the camera centre, then the points Qhull gets (x y z each)
  coords.insert(coords.end(), {0.0, 0.0, 0.0});
  ViewContextResult result;
  result.points = 1;
  if (options.prefilter) {
    // Rows first (in row order), then the columns of what the rows kept, each in row order;
    // kChainsAtOnce lines at a time, their survivors appended in line order.
    const int height = depth_mm.height;
    // Buffers kept per thread across frames (a frame's chains alone are ~0.6 MB: allocated
    // afresh they cost page faults each frame).
    thread_local Scratch scratch;
    std::vector<Chain>& chains = scratch.chains;
    chains.resize(kChainsAtOnce);
    for (Chain& c : chains) c.Reserve(static_cast<std::size_t>(std::max(depth_mm.width, height)));
    const auto z_m = [&](int col, int row) { return depth_mm.at(col, row) / 1000.0; };
    const auto row_point = [&](const Chain& c, const LinePoint& q) {
      return k.BackProject(q.along, c.line, z_m(q.along, c.line));
    };
    const auto column_point = [&](const Chain& c, const LinePoint& q) {
      return k.BackProject(c.line, q.along, z_m(c.line, q.along));
    };
    ChainCounters counters;
    std::vector<std::uint32_t>& column_size = scratch.column_size;
    column_size.assign(width + 1, 0);
    std::vector<std::uint32_t>& kept_cols = scratch.kept_cols;  // the rows' survivors, in row order
    std::vector<std::uint32_t>& kept_rows = scratch.kept_rows;
    kept_cols.clear();
    kept_rows.clear();
    for (int row0 = 0; row0 < height; row0 += static_cast<int>(kChainsAtOnce)) {
      const int rows = std::min(static_cast<int>(kChainsAtOnce), height - row0);
      for (int i = 0; i < rows; ++i) {
        Chain& c = chains[static_cast<std::size_t>(i)];
        const int row = row0 + i;
        c.Start(row, (row - k.cy) / k.fy);
        AddRow(depth_mm.pixels.data() + static_cast<std::size_t>(row) * width, depth_mm.width, k,
               c);
        result.points += c.count;
      }
      RunChains(chains.data(), static_cast<std::size_t>(rows), row_point, counters);
      for (int i = 0; i < rows; ++i) {
        const Chain& c = chains[static_cast<std::size_t>(i)];
        for (std::uint32_t j = 0; j < c.size; ++j) {
          const int col = c.kept[j].along;
          kept_cols.push_back(static_cast<std::uint32_t>(col));
          kept_rows.push_back(static_cast<std::uint32_t>(c.line));
          ++column_size[static_cast<std::size_t>(col) + 1];
        }
      }
    }
    // Stable counting sort by column: each column's points stay in row order.
    for (std::size_t col = 0; col < width; ++col) column_size[col + 1] += column_size[col];
    std::vector<std::uint32_t>& by_column = scratch.by_column;
    by_column.resize(kept_rows.size());
    {
      std::vector<std::uint32_t>& fill = scratch.fill;
      fill.assign(column_size.begin(), column_size.end() - 1);
      for (std::size_t i = 0; i < kept_rows.size(); ++i)
        by_column[fill[kept_cols[i]]++] = kept_rows[i];
    }
    for (std::size_t col0 = 0; col0 < width; col0 += kChainsAtOnce) {
      const std::size_t count = std::min(kChainsAtOnce, width - col0);
      for (std::size_t i = 0; i < count; ++i) {
        Chain& c = chains[i];
        const int col = static_cast<int>(col0 + i);
        c.Start(col, (col - k.cx) / k.fx);
        for (std::uint32_t j = column_size[col0 + i]; j < column_size[col0 + i + 1]; ++j) {
          const int row = static_cast<int>(by_column[j]);
          const Eigen::Vector3d p = k.BackProject(col, row, z_m(col, row));
          c.Add(row, p.y(), p.z());
        }
      }
      RunChains(chains.data(), count, column_point, counters);
      for (std::size_t i = 0; i < count; ++i) {
        const Chain& c = chains[i];
        for (std::uint32_t j = 0; j < c.size; ++j) {
          const Eigen::Vector3d p = column_point(c, c.kept[j]);
          coords.insert(coords.end(), {p.x(), p.y(), p.z()});
        }
      }
    }
    result.side_tests = counters.steps;
    result.exact_side_tests = counters.exact;
  } else {
    for (int row = 0; row < depth_mm.height; ++row) {
      for (int col = 0; col < depth_mm.width; ++col) {
        const std::uint16_t raw = depth_mm.at(col, row);
        if (raw == 0) continue;
        const Eigen::Vector3d p = k.BackProject(col, row, raw / 1000.0);
        coords.insert(coords.end(), {p.x(), p.y(), p.z()});
        ++result.points;
      }
    }
  }
  result.hull_input = coords.size() / 3;
  auto volume = QhullVolume(coords);
  if (!volume) return volume.error();
  result.volume_m3 = *volume;
  return result;
}

}  // namespace rio10
