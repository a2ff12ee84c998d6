#include "eval/scoring/filter_scores.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

// stats.txt with one val row (seq01_02) and one test row (seq01_03), as the official one.
void WriteValAndTestRows(const std::filesystem::path& path) {
  testing::WriteTextFile(
      path,
      "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n"
      "seq01_02/frame-000000\t0.1\t0.9\t0.05\t10.0\t40.0\t3.0\t100.0\n"
      "seq01_03/frame-000000\t0.1\t0.9\t0.05\t10.0\t40.0\t3.0\t100.0\n");
}

TEST(FilterScores, ErrorsOfOneSplitScoreOnlyThatSplitsRows) {
  testing::TempDir dir;
  WriteValAndTestRows(dir / "stats.txt");
  testing::WriteTextFile(dir / "errors.txt", "seq01_02/frame-000000 0 0 0.01\n");
  const Expected<FilterScoring> scoring =
      ScoreFiltersOfFiles(dir / "stats.txt", dir / "errors.txt", std::nullopt);
  ASSERT_TRUE(scoring.ok()) << scoring.message();
  ASSERT_TRUE(scoring->inferred_split.has_value());
  EXPECT_EQ(*scoring->inferred_split, Split::kVal);
  EXPECT_EQ(scoring->frames, 1u);
  const nlohmann::json json = FilterScoresJson(*scoring);
  ASSERT_EQ(json.size(), 9u);
  EXPECT_EQ(json[0]["name"], "well-textured");
  EXPECT_DOUBLE_EQ(json[0]["e_f_0.15"].get<double>(), 1.0);
  EXPECT_THAT(FormatFilterTable(*scoring), HasSubstr("(1 frames with statistics)"));
}

// The official evaluator writes DCRE -1 for a frame without a depth map: a failure, counted.
TEST(FilterScores, OfficialMinusOneDcreIsAFailureAndCounted) {
  testing::TempDir dir;
  WriteValAndTestRows(dir / "stats.txt");
  testing::WriteTextFile(dir / "errors.txt", "seq01_02/frame-000000 0.01 0.5 -1\n");
  const Expected<FilterScoring> scoring =
      ScoreFiltersOfFiles(dir / "stats.txt", dir / "errors.txt", std::nullopt);
  ASSERT_TRUE(scoring.ok()) << scoring.message();
  EXPECT_EQ(scoring->unmeasured_frames, 1u);
  EXPECT_DOUBLE_EQ(FilterScoresJson(*scoring)[0]["e_f_0.15"].get<double>(), 0.0);
  // The control: a measured DCRE below 0.15 is a success and nothing is counted.
  testing::WriteTextFile(dir / "errors.txt", "seq01_02/frame-000000 0.01 0.5 0.1\n");
  const Expected<FilterScoring> control =
      ScoreFiltersOfFiles(dir / "stats.txt", dir / "errors.txt", std::nullopt);
  ASSERT_TRUE(control.ok()) << control.message();
  EXPECT_EQ(control->unmeasured_frames, 0u);
  EXPECT_DOUBLE_EQ(FilterScoresJson(*control)[0]["e_f_0.15"].get<double>(), 1.0);
}

TEST(FilterScores, WithoutErrorsOnlyCountsAndEveryRow) {
  testing::TempDir dir;
  WriteValAndTestRows(dir / "stats.txt");
  const Expected<FilterScoring> scoring = ScoreFiltersOfFiles(dir / "stats.txt", {}, std::nullopt);
  ASSERT_TRUE(scoring.ok()) << scoring.message();
  EXPECT_FALSE(scoring->inferred_split.has_value());
  EXPECT_EQ(scoring->frames, 2u);
  EXPECT_FALSE(FilterScoresJson(*scoring)[0].contains("e_f_0.15"));
  EXPECT_THAT(FormatFilterTable(*scoring), ::testing::StartsWith("filter "));
}

TEST(FilterScores, UnreadableStatsNameTheFile) {
  testing::TempDir dir;
  EXPECT_THAT(ScoreFiltersOfFiles(dir / "none.txt", {}, std::nullopt).message(),
              HasSubstr("none.txt"));
}

}  // namespace
}  // namespace rio10
