// Context's prefilter against the first implementation of the same rule (kept here as the
// reference: points behind pointers, the tolerance test with its three norms, one chain at a
// time): the points handed to Qhull and the volume must be the same to the bit, on the depth
// maps of a synthetic world and on noisy ones where near-ties are common.
#include <gtest/gtest.h>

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

void ExpectSameAsReference(const DepthImage& depth, const Intrinsics& k, const std::string& what) {
  const ViewContextResult fast = ViewContext(depth, k).value();
  const ViewContextResult reference = ReferenceViewContext(depth, k);
  EXPECT_EQ(fast.points, reference.points) << what;
  EXPECT_EQ(fast.hull_input, reference.hull_input) << what;
  EXPECT_EQ(fast.volume_m3, reference.volume_m3) << what;  // to the bit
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

}  // namespace
}  // namespace rio10
