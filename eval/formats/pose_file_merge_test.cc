// Merging pose files: exact duplicates kept once, conflicts refused with both files and lines,
// the confidence column kept or refused when mixed.
#include "eval/formats/pose_file_merge.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace rio10 {
namespace {

using ::testing::HasSubstr;

PoseFile Parse(const std::string& text, const std::string& name) {
  return ParsePoseFile(text, name);
}

TEST(PoseFileMerge, MergesInFrameOrderAndKeepsExactDuplicatesOnce) {
  const PoseFile a = Parse(
      "seq02_02/frame-000001 1 0 0 0 1 2 3\n"
      "seq01_02/frame-000000 1 0 0 0 0 0 0\n",
      "a.txt");
  const PoseFile b = Parse(
      "# b\n"
      "seq01_02/frame-000001 1 0 0 0 0.5 0 0\n"
      "seq02_02/frame-000001 1 0 0 0 1 2 3\n",
      "b.txt");
  const auto merge = MergePoseFiles({a, b});
  ASSERT_TRUE(merge) << merge.message();
  ASSERT_EQ(merge->records.size(), 3u);
  EXPECT_EQ(merge->records[0].frame.ToString(), "seq01_02/frame-000000");
  EXPECT_EQ(merge->records[1].frame.ToString(), "seq01_02/frame-000001");
  EXPECT_EQ(merge->records[2].frame.ToString(), "seq02_02/frame-000001");
  EXPECT_EQ(merge->exact_duplicates, 1u);
  ASSERT_EQ(merge->exact_examples.size(), 1u);
  EXPECT_EQ(DescribeDuplicate(merge->exact_examples[0]),
            "frame seq02_02/frame-000001: a.txt line 1 and b.txt line 3");
  EXPECT_FALSE(merge->has_confidence);
}

TEST(PoseFileMerge, RefusesAConflictNamingBothFilesAndLines) {
  const PoseFile a = Parse("seq01_02/frame-000000 1 0 0 0 0 0 0\n", "a.txt");
  const PoseFile b = Parse(
      "seq01_02/frame-000003 1 0 0 0 0 0 0\n"
      "seq01_02/frame-000000 1 0 0 0 0 0 0.001\n",
      "b.txt");
  const auto merge = MergePoseFiles({a, b});
  ASSERT_FALSE(merge);
  EXPECT_THAT(merge.message(), HasSubstr("1 frame(s) have different poses"));
  EXPECT_THAT(merge.message(),
              HasSubstr("frame seq01_02/frame-000000: a.txt line 1 and b.txt line 2"));
}

TEST(PoseFileMerge, ADifferentConfidenceIsAConflict) {
  const PoseFile a = Parse("seq01_02/frame-000000 1 0 0 0 0 0 0 0.5\n", "a.txt");
  const PoseFile b = Parse("seq01_02/frame-000000 1 0 0 0 0 0 0 0.7\n", "b.txt");
  EXPECT_FALSE(MergePoseFiles({a, b}));
}

TEST(PoseFileMerge, KeepsTheConfidenceColumnAndRefusesAMix) {
  const PoseFile a = Parse("seq01_02/frame-000000 1 0 0 0 0 0 0 0.5\n", "a.txt");
  const PoseFile b = Parse("seq01_02/frame-000001 1 0 0 0 0 0 0 0.25\n", "b.txt");
  const PoseFile c = Parse("seq01_02/frame-000002 1 0 0 0 0 0 0\n", "c.txt");
  const auto both = MergePoseFiles({a, b});
  ASSERT_TRUE(both);
  EXPECT_TRUE(both->has_confidence);
  EXPECT_EQ(both->records[1].confidence, 0.25);
  EXPECT_THAT(FormatPoseFile(both->records), HasSubstr(" 0.25\n"));
  const auto mixed = MergePoseFiles({a, b, c});
  ASSERT_FALSE(mixed);
  EXPECT_THAT(mixed.message(), HasSubstr("with a confidence column (a.txt, b.txt)"));
  EXPECT_THAT(mixed.message(), HasSubstr("without (c.txt)"));
  PoseFileMergeOptions drop;
  drop.drop_confidence = true;
  const auto dropped = MergePoseFiles({a, b, c}, drop);
  ASSERT_TRUE(dropped);
  EXPECT_FALSE(dropped->has_confidence);
  EXPECT_FALSE(dropped->records[0].confidence.has_value());
}

TEST(PoseFileMerge, NonFiniteLinesAreLeftOutAndAFiniteTwinIsNoConflict) {
  const PoseFile a = Parse(
      "seq01_02/frame-000000 nan nan nan nan nan nan nan\n"
      "seq01_02/frame-000001 1 0 0 0 0 0 0\n",
      "a.txt");
  const PoseFile b = Parse("seq01_02/frame-000000 1 0 0 0 1 0 0\n", "b.txt");
  const auto merge = MergePoseFiles({a, b});
  ASSERT_TRUE(merge) << merge.message();
  EXPECT_EQ(merge->records.size(), 2u);
  EXPECT_EQ(merge->non_finite_dropped, 1u);
}

TEST(PoseFileMerge, AnUnusableFileIsRefusedByName) {
  const PoseFile a = Parse("seq01_02/frame-000000 1 0 0 0 0 0 0\n", "a.txt");
  const PoseFile bad = Parse("seq01_02/frame-000001 1 0 0\n", "bad.txt");
  const auto merge = MergePoseFiles({a, bad});
  ASSERT_FALSE(merge);
  EXPECT_THAT(merge.message(), HasSubstr("bad.txt is unusable"));
}

}  // namespace
}  // namespace rio10
