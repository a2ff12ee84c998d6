#include "metrics/pose_novelty_bound.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "metrics/dcre.h"
#include "metrics/pose_novelty_rows.h"

namespace rio10 {
namespace {

// Slanted wall, a box with sharp depth edges, a hole; 8 px bands with ragged right edges.
DepthImage SceneDepth(int w, int h) {
  DepthImage depth(w, h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      double d_mm = 1800 + 4.0 * c + 2.0 * r + 60 * std::sin(c * 0.11) * std::cos(r * 0.07);
      if (c > w / 3 && c < w / 2 && r > h / 4 && r < h / 2) d_mm = 700;
      if (c < w / 6 && r > 2 * h / 3) d_mm = 0;
      depth.at(c, r) = static_cast<std::uint16_t>(std::lround(d_mm));
    }
  return depth;
}

// For random relative poses (small to large, some putting points behind the camera), each
// band's lower bound never exceeds the band's exact sum, and the estimate is in [0, count].
TEST(PoseNoveltyBound, NeverExceedsTheExactSumOfItsPixels) {
  const int w = 93, h = 70;
  const DepthImage depth = SceneDepth(w, h);
  const Intrinsics k{80, 82, 45.5, 33.2, w, h};
  const double inv_diagonal = 1.0 / std::sqrt(double(w) * w + double(h) * h);
  NoveltyTiles fine, coarse;
  MakeNoveltyTiles(depth, 8, 4, &fine, &coarse);
  ASSERT_EQ(fine.band_first.size(), 10u);  // ceil(70 / 8) bands + 1
  ASSERT_EQ(fine.size() % 8, 0u);
  ASSERT_EQ(coarse.size() % 8, 0u);
  double pixels = 0;
  for (double c : fine.count) pixels += c;
  double coarse_pixels = 0;
  for (double c : coarse.count) coarse_pixels += c;
  EXPECT_EQ(pixels, coarse_pixels);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  int bounded = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double scale = trial % 3 == 0 ? 0.01 : trial % 3 == 1 ? 0.1 : 1.0;
    Eigen::Isometry3d rel = Eigen::Isometry3d::Identity();
    rel.linear() = Eigen::AngleAxisd(scale * std::abs(n(rng)),
                                     Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized())
                       .toRotationMatrix();
    rel.translation() = scale * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const NoveltyBoundSetup setup = MakeNoveltyBoundSetup(rel, k, inv_diagonal);
    for (const int simd : {0, 1, 2}) {
      pose_novelty_internal::LimitSimdForTesting(simd);
      const DisplacementRows rows(depth, k, rel, {});
      for (std::size_t b = 0; b + 1 < fine.band_first.size(); ++b) {
        const NoveltyBound bound =
            BoundTiles(fine, fine.band_first[b], fine.band_first[b + 1], setup);
        const int row = static_cast<int>(b) * 8;
        const double exact = rows.SumNormalized(row, std::min(row + 8, h));
        EXPECT_LE(bound.lower_bound, exact * (1 + 1e-12)) << trial << " " << simd << " " << b;
        EXPECT_GE(bound.lower_bound, 0.0);
        bounded += bound.lower_bound > 0.5 * exact;
      }
      const NoveltyBound whole = BoundTiles(coarse, 0, coarse.size(), setup);
      EXPECT_LE(whole.lower_bound, rows.SumNormalized(0, h) * (1 + 1e-12)) << trial << " " << simd;
      EXPECT_GE(whole.estimate, 0.0);
      EXPECT_LE(whole.estimate, pixels);
    }
  }
  pose_novelty_internal::LimitSimdForTesting(-1);
  EXPECT_GT(bounded, 1000);  // and it is not vacuous: often above half the exact sum
}

void ExpectSameTiles(const NoveltyTiles (&tiles)[2][2]) {
  for (int level = 0; level < 2; ++level) {
    const NoveltyTiles& a = tiles[0][level];
    const NoveltyTiles& b = tiles[1][level];
    EXPECT_EQ(a.col_mid, b.col_mid);
    EXPECT_EQ(a.row_mid, b.row_mid);
    EXPECT_EQ(a.w_mid, b.w_mid);
    EXPECT_EQ(a.col_half, b.col_half);
    EXPECT_EQ(a.row_half, b.row_half);
    EXPECT_EQ(a.w_half, b.w_half);
    EXPECT_EQ(a.count, b.count);
    EXPECT_EQ(a.band_first, b.band_first);
  }
}

// The SSE4.1 scans of the depth map (whole 8 x 8 tiles, eight-pixel rows at the right edge)
// build exactly the tiles of the scalar scan: a scene with ragged edges, random depths with
// holes (every tile shape: empty rows, single pixels), an empty map, the dataset's size.
TEST(PoseNoveltyBound, TilesDoNotDependOnTheSimdWidth) {
  std::vector<DepthImage> depths = {SceneDepth(101, 77), SceneDepth(540, 960), DepthImage(37, 19)};
  std::mt19937 rng(3);
  for (const int percent_valid : {2, 30, 97}) {
    DepthImage random(83, 45);
    for (std::uint16_t& d : random.pixels) {
      d = static_cast<std::uint16_t>(
          static_cast<int>(rng() % 100) < percent_valid ? 1 + rng() % 65535 : 0);
    }
    depths.push_back(random);
  }
  for (const DepthImage& depth : depths) {
    SCOPED_TRACE(std::to_string(depth.width) + "x" + std::to_string(depth.height));
    NoveltyTiles tiles[2][2];
    for (const int simd : {0, 1}) {
      pose_novelty_internal::LimitSimdForTesting(simd);
      MakeNoveltyTiles(depth, 8, 8, &tiles[simd][0], &tiles[simd][1]);
    }
    pose_novelty_internal::LimitSimdForTesting(-1);
    ExpectSameTiles(tiles);
  }
}

// The three widths compute the same bound up to rounding.
TEST(PoseNoveltyBound, SimdWidthsAgree) {
  const DepthImage depth = SceneDepth(64, 48);
  const Intrinsics k{60, 60, 31.5, 23.5, 64, 48};
  NoveltyTiles fine, coarse;
  MakeNoveltyTiles(depth, 8, 8, &fine, &coarse);
  Eigen::Isometry3d rel = Eigen::Isometry3d::Identity();
  rel.linear() =
      Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  rel.translation() = Eigen::Vector3d(0.05, -0.02, 0.03);
  const NoveltyBoundSetup setup = MakeNoveltyBoundSetup(rel, k, 1.0 / 80.0);
  NoveltyBound at[3];
  for (const int simd : {0, 1, 2}) {
    pose_novelty_internal::LimitSimdForTesting(simd);
    at[simd] = BoundTiles(fine, 0, fine.size(), setup);
  }
  pose_novelty_internal::LimitSimdForTesting(-1);
  EXPECT_GT(at[0].lower_bound, 0.0);
  for (int simd : {1, 2}) {
    EXPECT_NEAR(at[simd].lower_bound, at[0].lower_bound, 1e-9 * at[0].lower_bound);
    EXPECT_NEAR(at[simd].estimate, at[0].estimate, 1e-9 * at[0].estimate);
  }
}

}  // namespace
}  // namespace rio10
