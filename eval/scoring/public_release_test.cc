#include "eval/scoring/public_release.h"

#include <gtest/gtest.h>

#include <vector>

namespace rio10 {
namespace {

using W = Withholding;

TEST(WithheldGroups, LargeGroupsArePublished) {
  const std::vector<std::size_t> sizes = {100, 250, 400};
  EXPECT_EQ(WithheldGroups(sizes, 750, 100),
            (std::vector<W>{W::kPublished, W::kPublished, W::kPublished}));
}

TEST(WithheldGroups, ASmallGroupAloneWouldBeTheParentMinusTheOthers) {
  // seq01 = 150 + 30 frames: publishing the 150 would give the 30 by difference.
  const std::vector<std::size_t> sizes = {150, 30};
  EXPECT_EQ(WithheldGroups(sizes, 180, 100),
            (std::vector<W>{W::kProtectsASmallGroup, W::kTooFewFrames}));
  // Two small groups of 60 together reach 100: the large one stays.
  const std::vector<std::size_t> three = {500, 60, 60};
  EXPECT_EQ(WithheldGroups(three, 620, 100),
            (std::vector<W>{W::kPublished, W::kTooFewFrames, W::kTooFewFrames}));
}

TEST(WithheldGroups, FramesInNoGroupCountAsHidden) {
  // 50 frames in no group (a statistic outside the bins): the smallest group joins them.
  const std::vector<std::size_t> sizes = {300, 200, 400};
  EXPECT_EQ(WithheldGroups(sizes, 950, 100),
            (std::vector<W>{W::kPublished, W::kProtectsASmallGroup, W::kPublished}));
  // 120 outside: already enough.
  EXPECT_EQ(WithheldGroups(sizes, 1020, 100),
            (std::vector<W>{W::kPublished, W::kPublished, W::kPublished}));
}

TEST(WithheldGroups, EmptyGroupsAndNoMinimum) {
  const std::vector<std::size_t> sizes = {0, 120, 0};
  EXPECT_EQ(WithheldGroups(sizes, 120, 100),
            (std::vector<W>{W::kPublished, W::kPublished, W::kPublished}));
  const std::vector<std::size_t> small = {3, 1};
  EXPECT_EQ(WithheldGroups(small, 4, 0), (std::vector<W>{W::kPublished, W::kPublished}));
  // A parent smaller than the minimum: every group is withheld, nothing more can be done.
  EXPECT_EQ(WithheldGroups(small, 4, 100), (std::vector<W>{W::kTooFewFrames, W::kTooFewFrames}));
}

TEST(WithheldReason, Texts) {
  EXPECT_EQ(WithheldReason(W::kTooFewFrames, 100), "fewer than 100 frames");
  EXPECT_EQ(WithheldReason(W::kTooFewFrames, 100, "predicted frames"),
            "fewer than 100 predicted frames");
  EXPECT_EQ(WithheldReason(W::kProtectsASmallGroup, 100),
            "protects a group of fewer than 100 frames");
  EXPECT_EQ(WithheldReason(W::kPublished, 100), "");
}

}  // namespace
}  // namespace rio10
