#include "eval/formats/stats_writer.h"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>

#include "eval/formats/stats_table.h"
#include "metrics/challenge_filters.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

FrameId Frame(int scene, int scan, int index) { return {{scene, scan}, index}; }

ChangeStats Values(double base) {
  return {0.1234 + base, 0.8, 0.0005, 11.3194, 40.5, 2.675, 650.0 + base};
}

TEST(StatsWriter, FormatsRowsByteForByte) {
  EXPECT_EQ(StatsHeaderLine(),
            "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n");
  const ChangeStats s{1.0, -0.00001, 0.5, 11.3194, 1234.56789, 2.675, 0.0};
  EXPECT_EQ(FormatStatsRow(Frame(2, 3, 42), s),
            "seq02_03/frame-000042\t1.0\t-0.0\t0.5\t11.319\t1234.568\t2.675\t0.0\n");
}

// A frame where nothing could be compared (both renders empty) prints `nan`, as Python's
// str(round(nan, 3)), and reads back as a frame in no challenge filter.
TEST(StatsWriter, NothingComparedIsNanAndInNoFilter) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ChangeStats empty{1.0, 1.0, nan, nan, 40.5, 0.5, 100.0};
  const std::string row = FormatStatsRow(Frame(1, 2, 7), empty);
  EXPECT_EQ(row, "seq01_02/frame-000007\t1.0\t1.0\tnan\tnan\t40.5\t0.5\t100.0\n");
  const auto table = ParseStatsTable(StatsHeaderLine() + row, "stats.txt");
  ASSERT_TRUE(table.ok()) << table.message();
  for (const ChallengeFilter f : AllChallengeFilters()) {
    EXPECT_FALSE(PassesFilter(f, table->rows[0].stats)) << ChallengeFilterName(f);
  }
  // The control: the same frame with values passes "low context".
  ChangeStats measured = empty;
  measured.semantic_change = 0;
  measured.geometric_change = 0;
  EXPECT_TRUE(PassesFilter(ChallengeFilter::kLowContext, measured));
}

TEST(StatsWriter, WritesASortedCompleteFileTheReaderAccepts) {
  testing::TempDir dir;
  const auto out = dir / "stats.txt";
  auto writer = StatsWriter::Open(out).value();
  ASSERT_TRUE(writer.Append({{Frame(1, 2, 5), Values(0)}, {Frame(1, 2, 1), Values(1)}}).ok());
  ASSERT_TRUE(writer.Append({{Frame(1, 2, 3), Values(2)}}).ok());
  EXPECT_FALSE(std::filesystem::exists(out));  // only the partial file while running
  ASSERT_TRUE(writer.Finish().ok());
  EXPECT_FALSE(std::filesystem::exists(writer.partial_path()));
  EXPECT_EQ(testing::ReadTextFile(out),
            StatsHeaderLine() +
                "seq01_02/frame-000001\t1.123\t0.8\t0.001\t11.319\t40.5\t2.675\t651.0\n"
                "seq01_02/frame-000003\t2.123\t0.8\t0.001\t11.319\t40.5\t2.675\t652.0\n"
                "seq01_02/frame-000005\t0.123\t0.8\t0.001\t11.319\t40.5\t2.675\t650.0\n");
  const StatsTable table = ReadStatsTable(out).value();
  ASSERT_EQ(table.rows.size(), 3u);
  EXPECT_EQ(table.Find(Frame(1, 2, 3))->pose_novelty, 652.0);
}

TEST(StatsWriter, ResumesAfterACrashMidWrite) {
  testing::TempDir dir;
  const auto out = dir / "stats.txt";
  {
    auto writer = StatsWriter::Open(out).value();
    ASSERT_TRUE(writer.Append({{Frame(3, 2, 0), Values(0)}, {Frame(3, 2, 1), Values(0)}}).ok());
    // The process "dies" here: no Finish(). Simulate a torn write of the next row.
    std::ofstream partial(writer.partial_path(), std::ios::app | std::ios::binary);
    partial << "seq03_02/frame-000002\t0.12";
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  auto resumed = StatsWriter::Open(out).value();
  EXPECT_TRUE(resumed.repaired_torn_line());
  EXPECT_EQ(resumed.size(), 2u);
  EXPECT_TRUE(resumed.HasFrame(Frame(3, 2, 1)));
  EXPECT_FALSE(resumed.HasFrame(Frame(3, 2, 2)));  // the torn row is redone
  ASSERT_TRUE(resumed.Append({{Frame(3, 2, 2), Values(0)}}).ok());
  EXPECT_FALSE(resumed.Append({{Frame(3, 2, 2), Values(0)}}).ok());  // never twice
  ASSERT_TRUE(resumed.Finish().ok());
  const StatsTable table = ReadStatsTable(out).value();
  EXPECT_EQ(table.rows.size(), 3u);
  EXPECT_EQ(testing::ReadTextFile(out).back(), '\n');
}

TEST(StatsWriter, ExtendsAFinishedFileAndKeepsItsRows) {
  testing::TempDir dir;
  const auto out = dir / "stats.txt";
  testing::WriteTextFile(out, StatsHeaderLine() + "seq05_02/frame-000007  0.5 0.25 0 1 2 3 4");
  auto writer = StatsWriter::Open(out).value();
  EXPECT_TRUE(writer.HasFrame(Frame(5, 2, 7)));
  ASSERT_TRUE(writer.Append({{Frame(5, 2, 1), Values(0)}}).ok());
  // Until Finish(), the old OUT is untouched.
  EXPECT_EQ(testing::ReadTextFile(out),
            StatsHeaderLine() + "seq05_02/frame-000007  0.5 0.25 0 1 2 3 4");
  ASSERT_TRUE(writer.Finish().ok());
  EXPECT_EQ(testing::ReadTextFile(out),
            StatsHeaderLine() +
                "seq05_02/frame-000001\t0.123\t0.8\t0.001\t11.319\t40.5\t2.675\t650.0\n"
                "seq05_02/frame-000007\t0.5\t0.25\t0\t1\t2\t3\t4\n");
}

TEST(StatsWriter, RefusesAFileThatIsNotStats) {
  testing::TempDir dir;
  const auto out = dir / "stats.txt";
  testing::WriteTextFile(out, "frame\tNSSD\n");
  const auto writer = StatsWriter::Open(out);
  ASSERT_FALSE(writer.ok());
  EXPECT_NE(writer.message().find("stats.txt"), std::string::npos) << writer.message();
}

TEST(StatsWriter, ResumesFromAPartialWithOnlyATornHeader) {
  testing::TempDir dir;
  const auto out = dir / "stats.txt";
  testing::WriteTextFile(dir / "stats.txt.partial", "frame\tNSS");
  auto writer = StatsWriter::Open(out).value();
  EXPECT_EQ(writer.size(), 0u);
  ASSERT_TRUE(writer.Append({{Frame(1, 2, 0), Values(0)}}).ok());
  ASSERT_TRUE(writer.Finish().ok());
  EXPECT_EQ(ReadStatsTable(out).value().rows.size(), 1u);
}

// A preamble (a shard's '#' header) stays on top of OUT and OUT.partial; a file with another
// preamble, or none, is refused instead of resumed.
TEST(StatsWriter, KeepsItsPreambleAndRefusesAnotherOne) {
  testing::TempDir dir;
  const auto out = dir / "stats.shard-0-of-2.txt";
  const std::string preamble = "# rio10 stats shard: 0/2\n# fingerprint: aa\n";
  auto writer = StatsWriter::Open(out, preamble).value();
  EXPECT_EQ(testing::ReadTextFile(writer.partial_path()), preamble + StatsHeaderLine());
  ASSERT_TRUE(writer.Append({{Frame(1, 2, 1), Values(1)}}).ok());
  // Resuming from the partial file with another preamble is refused; with the same, resumed.
  const auto other = StatsWriter::Open(out, "# rio10 stats shard: 0/2\n# fingerprint: bb\n");
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.message().find("other inputs"), std::string::npos) << other.message();
  EXPECT_FALSE(StatsWriter::Open(out).ok());
  auto resumed = StatsWriter::Open(out, preamble).value();
  EXPECT_TRUE(resumed.HasFrame(Frame(1, 2, 1)));
  ASSERT_TRUE(resumed.Append({{Frame(1, 2, 0), Values(0)}}).ok());
  ASSERT_TRUE(resumed.Finish().ok());
  const std::string text = testing::ReadTextFile(out);
  EXPECT_EQ(text, preamble + StatsHeaderLine() + FormatStatsRow(Frame(1, 2, 0), Values(0)) +
                      FormatStatsRow(Frame(1, 2, 1), Values(1)));
  EXPECT_EQ(StatsPreamble(text), preamble);
  // The finished file: the same preamble resumes it, a plain run is told it is a shard file.
  EXPECT_EQ(StatsWriter::Open(out, preamble).value().size(), 2u);
  const auto plain = StatsWriter::Open(out);
  ASSERT_FALSE(plain.ok());
  EXPECT_NE(plain.message().find("--merge"), std::string::npos) << plain.message();
  // Row line numbers in messages are the file's own (the preamble counts).
  const auto bad =
      ReadStatsRowLines(preamble + StatsHeaderLine() + "seq01_02/frame-000000 1\n", "shard.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("shard.txt:4:"), std::string::npos) << bad.message();
}

}  // namespace
}  // namespace rio10
