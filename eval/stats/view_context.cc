#include "eval/stats/view_context.h"

#include <cmath>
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

struct GridPoint {
  Eigen::Vector3d p;
  int col, row;
};

// p_mid lies in the triangle (0, a, b) (all three in one plane through the origin, p_mid's ray
// between those of a and b): on the origin's side of the segment a-b or on it, to 1e-12
// relative (so that the collinear points of a flat surface go too; what that can move is far
// below Qhull's own precision).
bool InsideCentreTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& p_mid,
                          const Eigen::Vector3d& b) {
  const Eigen::Vector3d n = a.cross(b);  // origin side: (b - a) x (0 - a) = a x b
  const Eigen::Vector3d ab = b - a, am = p_mid - a;
  const double side = ab.cross(am).dot(n);
  return side >= -1e-12 * ab.norm() * am.norm() * n.norm();
}

// Keeps the points of one row (or column), given in ray order, that may be hull vertices.
void ConvexChain(const std::vector<const GridPoint*>& line, std::vector<const GridPoint*>* kept) {
  const std::size_t start = kept->size();
  for (const GridPoint* q : line) {
    while (kept->size() >= start + 2 &&
           InsideCentreTriangle((*kept)[kept->size() - 2]->p, kept->back()->p, q->p)) {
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
  std::vector<GridPoint> grid;
  grid.reserve(depth_mm.pixels.size());
  for (int row = 0; row < depth_mm.height; ++row) {
    for (int col = 0; col < depth_mm.width; ++col) {
      const std::uint16_t raw = depth_mm.at(col, row);
      if (raw != 0) grid.push_back({k.BackProject(col, row, raw / 1000.0), col, row});
    }
  }
  ViewContextResult result;
  result.points = grid.size() + 1;
  std::vector<const GridPoint*> survivors;
  if (options.prefilter) {
    // Rows: grid is in row-major order already.
    std::vector<const GridPoint*> line, by_rows;
    for (std::size_t i = 0; i < grid.size();) {
      line.clear();
      const int row = grid[i].row;
      for (; i < grid.size() && grid[i].row == row; ++i) line.push_back(&grid[i]);
      ConvexChain(line, &by_rows);
    }
    // Columns of what the rows kept (by_rows is row-major, so each column is in row order).
    std::vector<std::vector<const GridPoint*>> columns(static_cast<std::size_t>(depth_mm.width));
    for (const GridPoint* q : by_rows) columns[static_cast<std::size_t>(q->col)].push_back(q);
    for (const auto& column : columns) ConvexChain(column, &survivors);
  } else {
    for (const GridPoint& q : grid) survivors.push_back(&q);
  }
  std::vector<double> coords;
  coords.reserve(3 * (survivors.size() + 1));
  coords.insert(coords.end(), {0.0, 0.0, 0.0});  // the camera centre
  for (const GridPoint* q : survivors) coords.insert(coords.end(), {q->p.x(), q->p.y(), q->p.z()});
  result.hull_input = survivors.size() + 1;
  auto volume = QhullVolume(coords);
  if (!volume) return volume.error();
  result.volume_m3 = *volume;
  return result;
}

}  // namespace rio10
