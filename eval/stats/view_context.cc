#include "eval/stats/view_context.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "metrics/dcre.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace rio10 {
namespace {

// p_mid lies in the triangle (0, a, b) (all three in one plane through the origin, p_mid's ray
// between those of a and b): on the origin's side of the segment a-b or on it, to 1e-12
// relative (so that the collinear points of a flat surface go too; what that can move is far
// below Qhull's own precision). This is the rule's definition, on the back-projected points;
// the chains below decide most steps without it (SurelyInside/SurelyOutside).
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
// 3.5u P^2). The band, with A M <= (A + M)^2 / 4 and N <= sqrt(g) P^2, is
// (A + M) P^2 ((A + M) (1.1e-11 sqrt(g) + 1e-13 (1 + sqrt(g))) / 4 + 1.1e-13 P sqrt(g)),
// 10x or more each of these, so a 2D side above it proves "inside", one below minus it
// "outside"; in between the definition decides, on the back-projected points (recomputed:
// BackProject is deterministic).

// A point of a line (an image row or column): its in-plane coordinates (u, z), a bound of its
// norm (r = |u| + sqrt(g) z >= |p|) and its pixel index along the line (the column of a row's
// point, the row of a column's).
struct LinePoint {
  double u = 0, z = 0, r = 0;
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
    points[count++] = {u_m, z_m, std::abs(u_m) + sqrt_g * z_m, index};
  }
};

constexpr std::size_t kChainsAtOnce = 4, kMaxChainsAtOnce = 4;

struct ChainCounters {
  std::size_t steps = 0;  // inside tests made
  std::size_t exact = 0;  // of which decided by InsideCentreTriangle (within the margin)
};

// Runs the chains to the end, one step of each in turn: a step pops the top when it lies in the
// triangle (centre, the one below it, the next point), else pushes the next point, which is the
// decision sequence of "for each point: pop while inside, then push". Several independent
// chains interleaved, without a branch on the decision, keep the core busy while one waits for
// its arithmetic. kept[0, size) holds the points that may be hull vertices.
// `back_project(chain, point)` gives a point's 3D coordinates, for the steps in the margin.
template <typename BackProjectFn>
void RunChains(Chain* chains, std::size_t count, const BackProjectFn& back_project,
               ChainCounters& counters) {
  // Each chain's walk as pointers (held in registers, not reloaded from the Chain): the next
  // point, the end, and the slot above the stack's top.
  struct Walk {
    const LinePoint* next;
    const LinePoint* end;
    LinePoint* above_top;
    LinePoint* two_kept;  // above_top >= two_kept: at least two kept
    double sqrt_g, band_length, band_norm;
  };
  Walk walks[kMaxChainsAtOnce];
  for (std::size_t k = 0; k < kMaxChainsAtOnce; ++k) {
    Chain& c = chains[std::min(k, count - 1)];
    const bool real = k < count;
    walks[k] = {c.points.data(), c.points.data() + (real ? c.count : 0),
                c.kept.data(),   c.kept.data() + 2,
                c.sqrt_g,        c.band_length,
                c.band_norm};
  }
  std::size_t steps = 0, exact = 0;
  const auto step = [&](Walk& w, std::size_t k) {
    if (w.next == w.end) return false;
    const bool two = w.above_top >= w.two_kept;
    const LinePoint& a = two ? w.above_top[-2] : *w.next;
    const LinePoint& m = two ? w.above_top[-1] : *w.next;
    const LinePoint& b = *w.next;
    const double dum = m.u - a.u, dzm = m.z - a.z;
    const double dub = b.u - a.u, dzb = b.z - a.z;
    const double side = (dub * dzm - dzb * dum) * (a.u * b.z - a.z * b.u);  // over g
    const double p = std::max(std::max(a.r, m.r), b.r);
    const double length =
        std::abs(dub) + std::abs(dum) + w.sqrt_g * (std::abs(dzb) + std::abs(dzm));
    const double band = length * p * p * (length * w.band_length + p * w.band_norm);
    // Equal depths: a row's (column's) Y (X) is then the same too, so the 3D side is 0.
    bool inside = (side > band) | ((a.z == m.z) & (m.z == b.z));
    const bool unsure = two & !inside & !(side < -band);
    steps += two;
    if (unsure) {
      ++exact;
      const Chain& c = chains[k];
      inside = InsideCentreTriangle(back_project(c, a), back_project(c, m), back_project(c, b));
    }
    const std::ptrdiff_t pop = two & inside;  // arithmetic, not a branch on the decision
    *w.above_top = b;
    w.above_top += 1 - 2 * pop;
    w.next += 1 - pop;
    return true;
  };
  static_assert(kMaxChainsAtOnce == 4);
  bool running = true;
  while (running) {
    running = step(walks[0], 0);
    running |= step(walks[1], 1);
    running |= step(walks[2], 2);
    running |= step(walks[3], 3);
  }
  for (std::size_t k = 0; k < count; ++k) {
    chains[k].size = static_cast<std::uint32_t>(walks[k].above_top - chains[k].kept.data());
  }
  counters.steps += steps;
  counters.exact += exact;
}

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
    std::vector<Chain> chains(kChainsAtOnce);
    for (Chain& c : chains) c.Reserve(static_cast<std::size_t>(std::max(depth_mm.width, height)));
    const auto z_m = [&](int col, int row) { return depth_mm.at(col, row) / 1000.0; };
    const auto row_point = [&](const Chain& c, const LinePoint& q) {
      return k.BackProject(q.along, c.line, z_m(q.along, c.line));
    };
    const auto column_point = [&](const Chain& c, const LinePoint& q) {
      return k.BackProject(c.line, q.along, z_m(c.line, q.along));
    };
    ChainCounters counters;
    std::vector<std::uint32_t> column_size(width + 1, 0);
    std::vector<std::uint32_t> kept_cols, kept_rows;  // the rows' survivors, in row order
    for (int row0 = 0; row0 < height; row0 += static_cast<int>(kChainsAtOnce)) {
      const int rows = std::min(static_cast<int>(kChainsAtOnce), height - row0);
      for (int i = 0; i < rows; ++i) {
        Chain& c = chains[static_cast<std::size_t>(i)];
        const int row = row0 + i;
        c.Start(row, (row - k.cy) / k.fy);
        for (int col = 0; col < depth_mm.width; ++col) {
          const std::uint16_t raw = depth_mm.at(col, row);
          if (raw == 0) continue;
          const Eigen::Vector3d p = k.BackProject(col, row, raw / 1000.0);
          c.Add(col, p.x(), p.z());
        }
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
    std::vector<std::uint32_t> by_column(kept_rows.size());
    {
      std::vector<std::uint32_t> fill(column_size.begin(), column_size.end() - 1);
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
