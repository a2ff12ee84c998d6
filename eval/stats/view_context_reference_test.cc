// Context's prefilter against the first implementation of the same rule (kept here as the
// reference: points behind pointers, the tolerance test in 3D with its three norms, one chain
// at a time): the points handed to Qhull and the volume must be the same to the bit, on the
// depth maps of a synthetic world and on ones built for near-ties (flat walls, depth steps,
// sparse rows, the rows and columns through the optical axis), where the 2D form of the test
// must hand the close calls to the 3D definition. Both walks are checked: eight lines in AVX-512
// lanes (where the CPU has them) and two per SSE2 register.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "eval/dataset/dataset.h"
#include "eval/stats/view_context.h"
#include "eval/synth/synth_dataset.h"
#include "metrics/dcre.h"
#include "tests/testing/temp_dir.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace rio10 {
namespace {

struct GridPoint {
  Eigen::Vector3d p;
  int col, row;
};

bool ReferenceInside(const Eigen::Vector3d& a, const Eigen::Vector3d& p_mid,
                     const Eigen::Vector3d& b) {
  const Eigen::Vector3d n = a.cross(b);
  const Eigen::Vector3d ab = b - a, am = p_mid - a;
  const double side = ab.cross(am).dot(n);
  return side >= -1e-12 * ab.norm() * am.norm() * n.norm();
}

void ReferenceChain(const std::vector<const GridPoint*>& line,
                    std::vector<const GridPoint*>* kept) {
  const std::size_t start = kept->size();
  for (const GridPoint* q : line) {
    while (kept->size() >= start + 2 &&
           ReferenceInside((*kept)[kept->size() - 2]->p, kept->back()->p, q->p)) {
      kept->pop_back();
    }
    kept->push_back(q);
  }
}

double ReferenceQhullVolume(std::vector<double>& coords) {
  const int n = static_cast<int>(coords.size() / 3);
  if (n < 4) return 0.0;
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, stderr);
  char options[] = "qhull Qt";
  const int exitcode = qh_new_qhull(qh, 3, n, coords.data(), False, options, nullptr, stderr);
  double volume = 0;
  if (exitcode == qh_ERRnone) {
    qh_getarea(qh, qh->facet_list);
    volume = qh->totvol;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return volume;
}

ViewContextResult ReferenceViewContext(DepthView depth_mm, const Intrinsics& intrinsics) {
  const Intrinsics k = IntrinsicsForDepth(intrinsics, depth_mm.width, depth_mm.height);
  std::vector<GridPoint> grid;
  for (int row = 0; row < depth_mm.height; ++row) {
    for (int col = 0; col < depth_mm.width; ++col) {
      const std::uint16_t raw = depth_mm.at(col, row);
      if (raw != 0) grid.push_back({k.BackProject(col, row, raw / 1000.0), col, row});
    }
  }
  std::vector<const GridPoint*> line, by_rows, survivors;
  for (std::size_t i = 0; i < grid.size();) {
    line.clear();
    const int row = grid[i].row;
    for (; i < grid.size() && grid[i].row == row; ++i) line.push_back(&grid[i]);
    ReferenceChain(line, &by_rows);
  }
  std::vector<std::vector<const GridPoint*>> columns(static_cast<std::size_t>(depth_mm.width));
  for (const GridPoint* q : by_rows) columns[static_cast<std::size_t>(q->col)].push_back(q);
  for (const auto& column : columns) ReferenceChain(column, &survivors);
  std::vector<double> coords = {0.0, 0.0, 0.0};
  for (const GridPoint* q : survivors) coords.insert(coords.end(), {q->p.x(), q->p.y(), q->p.z()});
  ViewContextResult result;
  result.points = grid.size() + 1;
  result.hull_input = survivors.size() + 1;
  result.volume_m3 = ReferenceQhullVolume(coords);
  return result;
}

// Both walks of the prefilter (AVX-512 lanes where this CPU has them, and the SSE2 one)
// against the reference; returns the prefilter's result (for its counters).
ViewContextResult ExpectSameAsReference(const DepthImage& depth, const Intrinsics& k,
                                        const std::string& what) {
  const ViewContextResult reference = ReferenceViewContext(depth, k);
  ViewContextOptions two_lanes;
  two_lanes.walk = ChainWalk::kTwoLanes;
  const ViewContextResult fast = ViewContext(depth, k).value();
  const ViewContextResult sse2 = ViewContext(depth, k, two_lanes).value();
  for (const ViewContextResult* walk : {&fast, &sse2}) {
    const std::string which = what + (walk == &fast ? ", widest walk" : ", two-lane walk");
    EXPECT_EQ(walk->points, reference.points) << which;
    EXPECT_EQ(walk->hull_input, reference.hull_input) << which;
    EXPECT_EQ(walk->volume_m3, reference.volume_m3) << which;  // to the bit
    EXPECT_LE(walk->exact_side_tests, walk->side_tests) << which;
  }
  EXPECT_EQ(fast.side_tests, sse2.side_tests) << what;
  EXPECT_EQ(fast.exact_side_tests, sse2.exact_side_tests) << what;
  return fast;
}

// Depth in mm of the plane n . p = d seen at each pixel (0 where it is behind the camera or
// beyond 65 m), rounded as a renderer's depth is.
DepthImage PlaneDepth(int w, int h, const Intrinsics& k, const Eigen::Vector3d& n, double d_m) {
  DepthImage depth(w, h);
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const Eigen::Vector3d ray((col - k.cx) / k.fx, (row - k.cy) / k.fy, 1.0);
      const double z_mm = 1000 * d_m / n.dot(ray);
      if (z_mm > 0.5 && z_mm < 65000)
        depth.at(col, row) = static_cast<std::uint16_t>(std::lround(z_mm));
    }
  }
  return depth;
}

TEST(ViewContextReference, SyntheticWorldDepthMapsGiveTheSameHullToTheBit) {
  const testing::TempDir dir("rio10-context-reference");
  SynthOptions synth;
  synth.root = dir / "world";
  synth.scenes = 1;
  synth.rescans = 2;
  synth.frames = 6;
  synth.quiet = true;
  ASSERT_TRUE(GenerateSynthDataset(synth));
  const Dataset dataset = Dataset::Open(synth.root).value();
  const std::vector<FrameId> frames = dataset.ListFrames(Split::kVal).value();
  ASSERT_EQ(frames.size(), 6u);
  for (const FrameId& frame : frames) {
    ExpectSameAsReference(ReadDepthPng(dataset.DepthPath(frame)).value(), SynthIntrinsics(),
                          frame.ToString());
  }
}

TEST(ViewContextReference, NoisyAndFlatDepthMapsGiveTheSameHullToTheBit) {
  std::mt19937 rng(17);
  const Intrinsics k{756.0, 756.8, 270.4, 492.9, 540, 960};
  for (int trial = 0; trial < 6; ++trial) {
    DepthImage depth(270, 480, 0);
    // Flat planes (collinear runs: ties of the tolerance), steps and noise, some holes.
    std::uniform_int_distribution<int> noise(-trial, trial);
    std::uniform_int_distribution<int> hole(0, 19);
    for (int row = 0; row < depth.height; ++row) {
      for (int col = 0; col < depth.width; ++col) {
        const int plane = 1500 + 2 * col + (trial % 2 ? row : 0) + (col > 130 ? 400 : 0);
        if (hole(rng) != 0) depth.at(col, row) = static_cast<std::uint16_t>(plane + noise(rng));
      }
    }
    ExpectSameAsReference(depth, k, "trial " + std::to_string(trial));
  }
}

// Integer cx, cy: row cy's plane and column cx's plane contain the optical axis (t = 0, and X
// = 0 exactly down column cx).
const Intrinsics kAxisIntrinsics{300.0, 310.0, 80.0, 60.0, 161, 121};

TEST(ViewContextReference, FlatWallsGiveTheSameHullToTheBit) {
  // Fronto-parallel walls (equal depths: exact ties, the 3D side is 0), walls turned about
  // either axis or both (collinear runs in every row or column), far and near.
  const Intrinsics& k = kAxisIntrinsics;
  std::size_t tests = 0, exact = 0;
  int wall = 0;
  for (const double d_m : {0.5, 2.0, 7.3}) {
    for (const Eigen::Vector3d& n :
         {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, 0, 1), Eigen::Vector3d(0, -0.45, 1),
          Eigen::Vector3d(0.2, 0.1, 1), Eigen::Vector3d(-0.9, 0.05, 0.4),
          Eigen::Vector3d(0.01, 0.002, 1)}) {
      const auto result = ExpectSameAsReference(PlaneDepth(k.width_px, k.height_px, k, n, d_m), k,
                                                "wall " + std::to_string(wall++));
      tests += result.side_tests;
      exact += result.exact_side_tests;
    }
  }
  // The margin hands over some close calls, and only a few.
  EXPECT_GT(exact, 0u);
  EXPECT_LT(exact * 100, tests);
}

TEST(ViewContextReference, StepsSparseRowsAndTheAxisGiveTheSameHullToTheBit) {
  const Intrinsics& k = kAxisIntrinsics;
  std::mt19937 rng(23);
  std::uniform_int_distribution<int> level(0, 3), coin(0, 1), narrow(0, 3);
  for (int trial = 0; trial < 8; ++trial) {
    DepthImage depth(k.width_px, k.height_px);
    for (int row = 0; row < depth.height; ++row) {
      const int kind = row % 7;
      for (int col = 0; col < depth.width; ++col) {
        int z_mm = 2000 + 250 * ((col / 9 + row / 11 + trial) % 4);          // depth steps
        if (trial % 2 == 1) z_mm = 1500 + narrow(rng);                       // near-equal depths
        if (kind == 1 && col != (row * 13 + trial) % depth.width) z_mm = 0;  // one pixel
        if (kind == 2) z_mm = 0;                                             // empty row
        if (kind == 3 && col % 2 == 1) z_mm = 0;                             // every other
        if (kind == 4 && col % 17 == 0) z_mm += 400 * level(rng) - 600;      // spikes
        if (row == 60 || col == 80) z_mm = 3000 + coin(rng);  // the rows/columns on the axis
        depth.at(col, row) = static_cast<std::uint16_t>(std::max(z_mm, 0));
      }
    }
    ExpectSameAsReference(depth, k, "trial " + std::to_string(trial));
  }
  // Only the axis row and column: a cross of points through the axis.
  DepthImage cross(k.width_px, k.height_px);
  for (int col = 0; col < cross.width; ++col) cross.at(col, 60) = 2500;
  for (int row = 0; row < cross.height; ++row)
    cross.at(80, row) = static_cast<std::uint16_t>(1800 + row);
  ExpectSameAsReference(cross, k, "cross");
  // One row, one column and a single pixel.
  DepthImage one_row(k.width_px, k.height_px);
  for (int col = 0; col < one_row.width; ++col)
    one_row.at(col, 17) = static_cast<std::uint16_t>(900 + 3 * col);
  ExpectSameAsReference(one_row, k, "one row");
  DepthImage one_pixel(k.width_px, k.height_px);
  one_pixel.at(5, 9) = 1234;
  ExpectSameAsReference(one_pixel, k, "one pixel");
}

}  // namespace
}  // namespace rio10
