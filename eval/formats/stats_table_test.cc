#include "eval/formats/stats_table.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

constexpr char kHeaderLine[] =
    "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n";

TEST(StatsTable, ReadsRowsFromFile) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "stats.txt",
                         std::string(kHeaderLine) +
                             "seq01_02/frame-000000\t0.123\t0.81\t0.05\t11.319\t40.5\t3.2\t120.0\n"
                             "seq01_02/frame-000001\t1.0\tnan\t0.5\t0.0\t7.2\t0.2\t650.0");
  const auto table = ReadStatsTable(dir / "stats.txt");
  ASSERT_TRUE(table.ok()) << table.message();
  ASSERT_EQ(table->rows.size(), 2u);
  const ChangeStats& s = table->rows[0].stats;
  EXPECT_DOUBLE_EQ(s.nssd, 0.123);
  EXPECT_DOUBLE_EQ(s.nccoeff, 0.81);
  EXPECT_DOUBLE_EQ(s.semantic_change, 0.05);
  EXPECT_DOUBLE_EQ(s.geometric_change, 11.319);
  EXPECT_DOUBLE_EQ(s.vol, 40.5);
  EXPECT_DOUBLE_EQ(s.context, 3.2);
  EXPECT_DOUBLE_EQ(s.pose_novelty, 120.0);
  const ChangeStats* second = table->Find(*ParseFrameId("seq01_02/frame-000001"));
  ASSERT_NE(second, nullptr);
  EXPECT_TRUE(std::isnan(second->nccoeff));
  EXPECT_EQ(table->Find(*ParseFrameId("seq01_02/frame-000002")), nullptr);
}

TEST(StatsTable, ErrorsNameLineAndValue) {
  const std::string row = "seq01_02/frame-000000\t0.1\t0.8\t0.05\t11.3\t40.5\t3.2\t120.0\n";
  auto bad_header = ParseStatsTable("frame\tNSSD\n" + row, "s.txt");
  ASSERT_FALSE(bad_header.ok());
  EXPECT_NE(bad_header.message().find("s.txt:1:"), std::string::npos);
  auto columns =
      ParseStatsTable(std::string(kHeaderLine) + "seq01_02/frame-000000\t0.1\n", "s.txt");
  ASSERT_FALSE(columns.ok());
  EXPECT_NE(columns.message().find("s.txt:2: expected 8 columns"), std::string::npos);
  auto number = ParseStatsTable(
      std::string(kHeaderLine) + "seq01_02/frame-000000\t0.1\t0.8\tx1\t11.3\t40.5\t3.2\t1\n",
      "s.txt");
  ASSERT_FALSE(number.ok());
  EXPECT_NE(number.message().find("SemanticChange: not a number: 'x1'"), std::string::npos);
  auto id =
      ParseStatsTable(std::string(kHeaderLine) + "seq1_02/frame-0\t1\t1\t1\t1\t1\t1\t1\n", "s.txt");
  ASSERT_FALSE(id.ok());
  EXPECT_NE(id.message().find("bad frame id 'seq1_02/frame-0'"), std::string::npos);
  auto twice = ParseStatsTable(std::string(kHeaderLine) + row + row, "s.txt");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.message().find(
                "s.txt:3: frame seq01_02/frame-000000 is listed twice (first on line 2)"),
            std::string::npos);
  EXPECT_FALSE(ReadStatsTable("/nonexistent/stats.txt").ok());
}

}  // namespace
}  // namespace rio10
