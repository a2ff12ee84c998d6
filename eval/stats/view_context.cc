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
// 3.5u P^2). The band below is 10x or more each of these, so a 2D side above it proves
// "inside", one below minus it "outside"; in between the definition decides, on the
// back-projected points (recomputed: BackProject is deterministic).
constexpr double kBandTolerance = 1e-11, kBandPoints = 1e-13, kBandArithmetic = 1e-13;

// One line (an image row or column) being walked: the in-plane coordinates of its valid
// pixels in order (u, z), a bound of each point's norm (r = |u| + sqrt(g) z >= |p|), the pixel
// index along the line, and the chain's stack of kept indices.
struct Chain {
  std::vector<double> u, z, r;
  std::vector<int> along;           // the column of a row's point, the row of a column's
  std::vector<std::uint32_t> kept;  // kept[0, size); one slot more for the branch-free push
  std::uint32_t count = 0, size = 0, next = 0;
  int line = 0;  // the row (of a row chain) or column
  double g = 1, sqrt_g = 1, band_rounding = 0;

  void Reserve(std::size_t points) {
    u.resize(points);
    z.resize(points);
    r.resize(points);
    along.resize(points);
    kept.resize(points + 1);
  }
  void Start(int line_index, double t) {
    line = line_index;
    g = 1 + t * t;
    sqrt_g = std::sqrt(g);
    band_rounding = kBandArithmetic * (1 + sqrt_g);
    count = size = next = 0;
  }
  void Add(int index, double u_m, double z_m) {
    u[count] = u_m;
    z[count] = z_m;
    r[count] = std::abs(u_m) + sqrt_g * z_m;
    along[count] = index;
    ++count;
  }
};

struct ChainCounters {
  std::size_t steps = 0;  // inside tests made
  std::size_t exact = 0;  // of which decided by InsideCentreTriangle (within the margin)
};

// Runs the chains to the end, one step of each in turn: a step pops the top when it lies in the
// triangle (centre, the one below it, the next point), else pushes the next point, which is the
// decision sequence of "for each point: pop while inside, then push". Several independent
// chains interleaved, without a branch on the decision, keep the core busy while one waits for
// its arithmetic. kept[0, size) holds the indices of the points that may be hull vertices.
// `back_project(chain, i)` gives the 3D point of chain's point i, for the steps in the margin.
template <typename BackProjectFn>
void RunChains(Chain* chains, std::size_t count, const BackProjectFn& back_project,
               ChainCounters& counters) {
  bool running = true;
  while (running) {
    running = false;
    for (std::size_t k = 0; k < count; ++k) {
      Chain& c = chains[k];
      if (c.next == c.count) continue;
      running = true;
      const bool two = c.size >= 2;
      const std::uint32_t below = two ? c.kept[c.size - 2] : 0, top = two ? c.kept[c.size - 1] : 0;
      const std::uint32_t next = c.next;
      const double ua = c.u[below], za = c.z[below], zm = c.z[top], zb = c.z[next];
      const double dum = c.u[top] - ua, dzm = zm - za;
      const double dub = c.u[next] - ua, dzb = zb - za;
      const double d_ab = ua * zb - za * c.u[next];
      const double side = (dub * dzm - dzb * dum) * d_ab * c.g;
      const double p = std::max(std::max(c.r[below], c.r[top]), c.r[next]);
      const double len_ab = std::abs(dub) + c.sqrt_g * std::abs(dzb);
      const double len_am = std::abs(dum) + c.sqrt_g * std::abs(dzm);
      const double n = c.sqrt_g * (std::abs(d_ab) + 1e-15 * p * p);
      const double band = len_ab * len_am * (kBandTolerance * n + c.band_rounding * p * p) +
                          kBandPoints * p * (len_ab + len_am) * n;
      // Equal depths: a row's (column's) Y (X) is then the same too, so the 3D side is 0.
      bool inside = (side > band) | ((za == zm) & (zm == zb));
      const bool unsure = two & !inside & !(side < -band);
      counters.steps += two;
      if (unsure) {
        ++counters.exact;
        inside = InsideCentreTriangle(back_project(c, below), back_project(c, top),
                                      back_project(c, next));
      }
      const bool pop = two & inside;
      c.kept[c.size] = next;
      c.size = pop ? c.size - 1 : c.size + 1;
      c.next += pop ? 0 : 1;
    }
  }
}

constexpr std::size_t kChainsAtOnce = 4;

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
    const auto row_point = [&](const Chain& c, std::uint32_t i) {
      return k.BackProject(c.along[i], c.line, z_m(c.along[i], c.line));
    };
    const auto column_point = [&](const Chain& c, std::uint32_t i) {
      return k.BackProject(c.line, c.along[i], z_m(c.line, c.along[i]));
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
          const int col = c.along[c.kept[j]];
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
