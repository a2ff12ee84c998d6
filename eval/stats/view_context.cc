#include "eval/stats/view_context.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "eval/stats/view_context_chains.h"
#include "metrics/dcre.h"

#include <emmintrin.h>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace rio10 {
namespace {

using view_context::Chain;
using view_context::ChainBuffers;
using view_context::ChainCounters;
using view_context::kChainsAtOnce;
using view_context::LineGeometry;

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
  ChainBuffers lines;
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
    scratch.lines.Reserve(static_cast<std::size_t>(std::max(depth_mm.width, height)));
    std::vector<Chain>& chains = scratch.lines.chains;
    const auto z_m = [&](int col, int row) { return depth_mm.at(col, row) / 1000.0; };
    const bool avx512 = options.walk == ChainWalk::kWidest && view_context::HaveAvx512Chains();
    const auto run_chains = [&](std::size_t count, bool rows, ChainCounters& counters) {
      const LineGeometry geometry{depth_mm, k, rows};
      if (avx512) {
        view_context::RunChainsAvx512(scratch.lines, count, geometry, counters);
      } else {
        view_context::RunChainsTwoLanes(scratch.lines, count, geometry, counters);
      }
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
      run_chains(static_cast<std::size_t>(rows), true, counters);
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
      run_chains(count, false, counters);
      for (std::size_t i = 0; i < count; ++i) {
        const Chain& c = chains[i];
        for (std::uint32_t j = 0; j < c.size; ++j) {
          const int row = c.kept[j].along;
          const Eigen::Vector3d p = k.BackProject(c.line, row, z_m(c.line, row));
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
