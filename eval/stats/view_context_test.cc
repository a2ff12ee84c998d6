#include "eval/stats/view_context.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

namespace rio10 {
namespace {

TEST(ViewContext, ConstantDepthGivesTheFrustumPyramid) {
  // Depth 2 m everywhere: the hull is the pyramid from the centre to the rectangle spanned by
  // the corner pixels (0, 0) and (W-1, H-1): base (W-1) d / fx by (H-1) d / fy, height d.
  const int w = 64, h = 48;
  const Intrinsics k{50, 60, 30.5, 20.25, w, h};
  const double d = 2.0;
  const double expected = (w - 1) * d / k.fx * ((h - 1) * d / k.fy) * d / 3;
  for (const bool prefilter : {true, false}) {
    const auto result = ViewContext(DepthImage(w, h, 2000), k, {prefilter}).value();
    EXPECT_NEAR(result.volume_m3, expected, 1e-12 * expected) << prefilter;
    EXPECT_EQ(result.points, static_cast<std::size_t>(w * h + 1));
  }
  // The prefilter leaves only the 4 corners and the centre. Equal depths in a row (column) are
  // exact ties that need no 3D test: the 3D side is exactly 0 there.
  const auto filtered = ViewContext(DepthImage(w, h, 2000), k).value();
  EXPECT_EQ(filtered.hull_input, 5u);
  EXPECT_GE(filtered.side_tests, static_cast<std::size_t>((w - 2) * h));
  EXPECT_EQ(filtered.exact_side_tests, 0u);
  EXPECT_EQ(ViewContext(DepthImage(w, h, 2000), k, {false}).value().side_tests, 0u);
}

TEST(ViewContext, UsesTheIntrinsicsScaledToTheDepthMap) {
  // Intrinsics given for a 2x wider image: fx, fy halve for the 64-wide depth map.
  const Intrinsics full{100, 120, 61, 40.5, 128, 96};
  const Intrinsics half{50, 60, 30.5, 20.25, 64, 48};
  EXPECT_DOUBLE_EQ(ViewContext(DepthImage(64, 48, 1500), full).value().volume_m3,
                   ViewContext(DepthImage(64, 48, 1500), half).value().volume_m3);
}

DepthImage Room(int w, int h) {
  DepthImage depth(w, h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      double d = 3000 - 0.004 * (c - w / 2.0) * (c - w / 2.0) + 2 * r + 40 * std::sin(r * 0.1);
      if (c > w / 3 && c < w / 2 && r > h / 2) d = 900 + 3 * c;  // an object in front
      if (r < 5 && c < 8) d = 0;                                 // holes
      depth.at(c, r) = static_cast<std::uint16_t>(d);
    }
  return depth;
}

TEST(ViewContext, PrefilterGivesQhullsVolumeOfAllPoints) {
  const Intrinsics k{480, 480, 269.5, 479.5, 540, 960};
  const DepthImage depth = Room(540, 960);
  const auto all = ViewContext(depth, k, {/*prefilter=*/false}).value();
  const auto filtered = ViewContext(depth, k).value();
  EXPECT_NEAR(filtered.volume_m3, all.volume_m3, 1e-9 * all.volume_m3);
  EXPECT_GT(all.volume_m3, 1.0);
  EXPECT_LT(filtered.hull_input, all.hull_input / 20);
}

TEST(ViewContext, DegenerateInputHasZeroVolume) {
  const Intrinsics k{50, 50, 10, 10, 20, 20};
  EXPECT_EQ(ViewContext(DepthImage(20, 20), k).value().volume_m3, 0.0);  // no valid pixel
  DepthImage one_row(20, 20);
  for (int c = 0; c < 20; ++c) one_row.at(c, 7) = static_cast<std::uint16_t>(1000 + 37 * c);
  // A row's points and the centre are coplanar.
  EXPECT_EQ(ViewContext(one_row, k).value().volume_m3, 0.0);
  EXPECT_EQ(ViewContext(one_row, k, {false}).value().volume_m3, 0.0);
  DepthImage two(20, 20);
  two.at(3, 4) = 1000;
  two.at(9, 12) = 2000;
  EXPECT_EQ(ViewContext(two, k).value().volume_m3, 0.0);  // 3 points
}

TEST(ViewContext, BadInputIsAnError) {
  DepthView broken(10, 10, {});
  EXPECT_FALSE(ViewContext(broken, Intrinsics{50, 50, 5, 5, 10, 10}).ok());
  EXPECT_FALSE(ViewContext(DepthImage(10, 10, 1), Intrinsics{0, 50, 5, 5, 10, 10}).ok());
}

}  // namespace
}  // namespace rio10
