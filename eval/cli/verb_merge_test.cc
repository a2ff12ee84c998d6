// `rio10 merge` as a real process: per-sequence files back into one, exact duplicates kept
// once, a conflict refused naming both files and lines with nothing written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "eval/formats/pose_file.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using testing::CliRun;
using ::testing::HasSubstr;
using testing::RunRio10;

class VerbMergeTest : public ::testing::Test {
 protected:
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  testing::TempDir dir_;
};

TEST_F(VerbMergeTest, MergesPerSequenceFilesAndReportsExactDuplicates) {
  testing::WriteTextFile(dir_ / "a" / "seq02_02.txt",
                         "seq02_02/frame-000001 1 0 0 0 1 2 3 0.5\n"
                         "seq02_02/frame-000000 1 0 0 0 1 2 2.5 0.25\n");
  testing::WriteTextFile(dir_ / "b" / "seq02_02.txt",
                         "# the same frame again, the same pose\n"
                         "seq02_02/frame-000001 1 0 0 0 1 2 3 0.5\n"
                         "seq01_02/frame-000007 0 1 0 0 0 0 0 1\n");
  const CliRun run = RunRio10(dir_.path(), {"merge", Path("a/seq02_02.txt"), Path("b/seq02_02.txt"),
                                            "--out", Path("all.txt")});
  ASSERT_EQ(run.exit_code, 0) << run.errors;
  EXPECT_THAT(run.errors, HasSubstr("1 exact duplicate line(s) kept once"));
  EXPECT_THAT(run.errors, HasSubstr("frame seq02_02/frame-000001: " + Path("a/seq02_02.txt") +
                                    " line 1 and " + Path("b/seq02_02.txt") + " line 2"));
  EXPECT_THAT(run.output, HasSubstr("3 poses with confidence"));
  const auto merged = ReadPoseFile(Path("all.txt"));
  ASSERT_TRUE(merged && merged->usable());
  ASSERT_EQ(merged->records.size(), 3u);
  EXPECT_TRUE(merged->has_confidence);
  EXPECT_EQ(merged->records[0].frame.ToString(), "seq01_02/frame-000007");
  EXPECT_EQ(merged->records[1].frame.ToString(), "seq02_02/frame-000000");
  EXPECT_EQ(merged->records[1].confidence, 0.25);
  EXPECT_EQ(merged->records[2].world_from_cam.translation, Eigen::Vector3d(1, 2, 3));
}

TEST_F(VerbMergeTest, AConflictNamesBothFilesAndLinesAndWritesNothing) {
  testing::WriteTextFile(dir_ / "a.txt", "seq01_02/frame-000000 1 0 0 0 0 0 0\n");
  testing::WriteTextFile(dir_ / "b.txt",
                         "seq01_02/frame-000001 1 0 0 0 0 0 0\n"
                         "seq01_02/frame-000000 1 0 0 0 0.1 0 0\n");
  const CliRun run =
      RunRio10(dir_.path(), {"merge", Path("a.txt"), Path("b.txt"), "--out", Path("all.txt")});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.errors, HasSubstr("frame seq01_02/frame-000000: " + Path("a.txt") +
                                    " line 1 and " + Path("b.txt") + " line 2"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "all.txt"));
}

TEST_F(VerbMergeTest, MixedConfidenceIsRefusedUnlessDropped) {
  testing::WriteTextFile(dir_ / "a.txt", "seq01_02/frame-000000 1 0 0 0 0 0 0 0.5\n");
  testing::WriteTextFile(dir_ / "b.txt", "seq01_02/frame-000001 1 0 0 0 0 0 0\n");
  const CliRun mixed =
      RunRio10(dir_.path(), {"merge", Path("a.txt"), Path("b.txt"), "--out", Path("all.txt")});
  EXPECT_EQ(mixed.exit_code, 1);
  EXPECT_THAT(mixed.errors, HasSubstr("--drop-confidence"));
  const CliRun dropped = RunRio10(dir_.path(), {"merge", Path("a.txt"), Path("b.txt"), "--out",
                                                Path("all.txt"), "--drop-confidence", "--quiet"});
  ASSERT_EQ(dropped.exit_code, 0) << dropped.errors;
  EXPECT_EQ(dropped.output, "");
  const auto merged = ReadPoseFile(Path("all.txt"));
  ASSERT_TRUE(merged);
  EXPECT_FALSE(merged->has_confidence);
}

TEST_F(VerbMergeTest, ABadLineIsPrintedWithFileAndLine) {
  testing::WriteTextFile(dir_ / "a.txt", "seq01_02/frame-000000 1 0 0 0 0 0 0\n");
  testing::WriteTextFile(dir_ / "bad.txt", "seq01_02/frame-000001 1 0 0\n");
  const CliRun run =
      RunRio10(dir_.path(), {"merge", Path("a.txt"), Path("bad.txt"), "--out", Path("all.txt")});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.errors, HasSubstr(Path("bad.txt") + ":1: error:"));
  EXPECT_EQ(
      RunRio10(dir_.path(), {"merge", Path("missing.txt"), "--out", Path("all.txt")}).exit_code, 2);
}

}  // namespace
}  // namespace rio10
