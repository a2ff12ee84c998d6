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
// below Qhull's own precision). The test is side >= -1e-12 |ab| |am| |n|; it is decided on the
// squares (no square root, no branch on the sign of side) unless they are within 1e-6 of a tie,
// far beyond the rounding of either form, where the norms decide as they always did.
bool InsideCentreTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& p_mid,
                          const Eigen::Vector3d& b) {
  const Eigen::Vector3d n = a.cross(b);  // origin side: (b - a) x (0 - a) = a x b
  const Eigen::Vector3d ab = b - a, am = p_mid - a;
  const double side = ab.cross(am).dot(n);
  const double outside = std::min(side, 0.0);
  const double outside_sq = outside * outside;
  const double tolerance_sq = 1e-24 * ab.squaredNorm() * am.squaredNorm() * n.squaredNorm();
  const bool surely_inside = outside_sq < tolerance_sq * (1 - 1e-6);
  const bool surely_outside = outside_sq > tolerance_sq * (1 + 1e-6);
  if (!(surely_inside | surely_outside)) {
    return side >= -1e-12 * ab.norm() * am.norm() * n.norm();
  }
  return surely_inside;
}

// One row's (or column's) convex chain in progress: its points in ray order, the indices kept
// so far (a stack) and the next point to add.
struct Chain {
  const std::vector<Eigen::Vector3d>* line = nullptr;
  std::vector<std::uint32_t> kept;  // kept[0, size); one slot more for the branch-free push
  std::uint32_t size = 0, next = 0;
};

// Runs the chains to the end, one step of each in turn: a step pops the top when it lies in the
// triangle (centre, the one below it, the next point), else pushes the next point, which is the
// decision sequence of "for each point: pop while inside, then push". Several independent
// chains interleaved, without a branch on the decision, keep the core busy while one waits for
// its arithmetic. kept[0, size) holds the indices of the points that may be hull vertices.
void RunChains(std::vector<Chain>& chains) {
  for (Chain& c : chains) {
    c.kept.resize(c.line->size() + 1);
    c.size = c.next = 0;
  }
  bool running = true;
  while (running) {
    running = false;
    for (Chain& c : chains) {
      const std::vector<Eigen::Vector3d>& line = *c.line;
      if (c.next == line.size()) continue;
      running = true;
      const bool two = c.size >= 2;
      const std::uint32_t below = two ? c.kept[c.size - 2] : 0, top = two ? c.kept[c.size - 1] : 0;
      const bool pop = two & InsideCentreTriangle(line[below], line[top], line[c.next]);
      c.kept[c.size] = c.next;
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
    std::vector<std::vector<Eigen::Vector3d>> columns(width);
    std::vector<std::vector<Eigen::Vector3d>> lines(kChainsAtOnce);
    std::vector<std::vector<int>> line_cols(kChainsAtOnce);
    std::vector<Chain> chains;
    for (int row0 = 0; row0 < depth_mm.height; row0 += static_cast<int>(kChainsAtOnce)) {
      const int rows = std::min(static_cast<int>(kChainsAtOnce), depth_mm.height - row0);
      chains.resize(static_cast<std::size_t>(rows));
      for (int r = 0; r < rows; ++r) {
        lines[r].clear();
        line_cols[r].clear();
        const int row = row0 + r;
        for (int col = 0; col < depth_mm.width; ++col) {
          const std::uint16_t raw = depth_mm.at(col, row);
          if (raw == 0) continue;
          lines[r].push_back(k.BackProject(col, row, raw / 1000.0));
          line_cols[r].push_back(col);
        }
        result.points += lines[r].size();
        chains[r].line = &lines[r];
      }
      RunChains(chains);
      for (int r = 0; r < rows; ++r) {
        for (std::uint32_t j = 0; j < chains[r].size; ++j) {
          const std::uint32_t i = chains[r].kept[j];
          columns[line_cols[r][i]].push_back(lines[r][i]);
        }
      }
    }
    for (std::size_t col0 = 0; col0 < width; col0 += kChainsAtOnce) {
      const std::size_t count = std::min(kChainsAtOnce, width - col0);
      chains.resize(count);
      for (std::size_t c = 0; c < count; ++c) chains[c].line = &columns[col0 + c];
      RunChains(chains);
      for (std::size_t c = 0; c < count; ++c) {
        for (std::uint32_t j = 0; j < chains[c].size; ++j) {
          const Eigen::Vector3d& p = columns[col0 + c][chains[c].kept[j]];
          coords.insert(coords.end(), {p.x(), p.y(), p.z()});
        }
      }
    }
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
