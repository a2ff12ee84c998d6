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
  if (outside_sq < tolerance_sq * (1 - 1e-6)) return true;
  if (outside_sq > tolerance_sq * (1 + 1e-6)) return false;
  return side >= -1e-12 * ab.norm() * am.norm() * n.norm();
}

// Keeps the points of one row (or column), given in ray order, that may be hull vertices:
// appends the indices (into `line`) of those kept to `kept`, in ray order.
void ConvexChain(const std::vector<Eigen::Vector3d>& line, std::vector<std::uint32_t>* kept) {
  const std::size_t start = kept->size();
  for (std::uint32_t q = 0; q < line.size(); ++q) {
    while (kept->size() >= start + 2 &&
           InsideCentreTriangle(line[(*kept)[kept->size() - 2]], line[kept->back()], line[q])) {
      kept->pop_back();
    }
    kept->push_back(q);
  }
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
    // Rows first (in row order), then the columns of what the rows kept, each in row order.
    std::vector<std::vector<Eigen::Vector3d>> columns(width);
    std::vector<Eigen::Vector3d> line;
    std::vector<int> line_cols;
    std::vector<std::uint32_t> kept;
    for (int row = 0; row < depth_mm.height; ++row) {
      line.clear();
      line_cols.clear();
      for (int col = 0; col < depth_mm.width; ++col) {
        const std::uint16_t raw = depth_mm.at(col, row);
        if (raw == 0) continue;
        line.push_back(k.BackProject(col, row, raw / 1000.0));
        line_cols.push_back(col);
      }
      result.points += line.size();
      kept.clear();
      ConvexChain(line, &kept);
      for (const std::uint32_t i : kept) columns[line_cols[i]].push_back(line[i]);
    }
    for (const auto& column : columns) {
      kept.clear();
      ConvexChain(column, &kept);
      for (const std::uint32_t i : kept) {
        coords.insert(coords.end(), {column[i].x(), column[i].y(), column[i].z()});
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
