// `rio10 stats --shard` and `--merge` from the command line: exit codes 0/1/2, the shard's
// progress and summary lines, the merged file equal to one run. Real `rio10` processes on a
// tiny synthetic world.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/testing/fixture_files.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using testing::CliRun;
using ::testing::HasSubstr;
using testing::RunRio10;

class VerbStatsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("rio10-verb-stats");
    world_ = (*dir_ / "world").string();
    const CliRun synth =
        RunRio10(dir_->path(), {"synth", "--out", world_, "--scenes", "1", "--rescans", "2",
                                "--frames", "5", "--width", "64", "--quiet"});
    ASSERT_EQ(synth.exit_code, 0) << synth.errors;
  }
  static void TearDownTestSuite() { delete dir_; }
  static CliRun Run(const std::vector<std::string>& args) { return RunRio10(dir_->path(), args); }
  static std::vector<std::string> Stats(const std::string& out) {
    return {"stats", "--data", world_, "--split", "val", "--out", out};
  }
  static testing::TempDir* dir_;
  static std::string world_;
};
testing::TempDir* VerbStatsTest::dir_ = nullptr;
std::string VerbStatsTest::world_;

TEST_F(VerbStatsTest, ShardsMergeToOneRunWithExitCodes) {
  const std::string whole = (*dir_ / "whole.txt").string();
  ASSERT_EQ(Run(Stats(whole)).exit_code, 0);
  const std::string out = (*dir_ / "sharded" / "stats.txt").string();
  std::vector<std::string> merge = {"stats", "--out", out, "--merge"};
  for (const int k : {1, 0}) {
    std::vector<std::string> args = Stats(out);
    args.insert(args.end(), {"--shard", std::to_string(k) + "/2"});
    const CliRun run = Run(args);
    ASSERT_EQ(run.exit_code, 0) << run.errors;
    EXPECT_THAT(run.errors, HasSubstr(k == 0 ? "shard 0/2: frames [0, 2) of 5"
                                             : "shard 1/2: frames [2, 5) of 5"));
    EXPECT_THAT(run.errors, HasSubstr("stats: " + std::string(k == 0 ? "2/2" : "3/3") + " frames"));
    merge.push_back(
        (*dir_ / "sharded" / ("stats.shard-" + std::to_string(k) + "-of-2.txt")).string());
  }
  const CliRun merged = Run(merge);
  ASSERT_EQ(merged.exit_code, 0) << merged.errors;
  EXPECT_THAT(merged.errors, HasSubstr("merged 2 of 2 shards, 5 of 5 frames"));
  EXPECT_EQ(testing::ReadTextFile(out), testing::ReadTextFile(whole));

  // A missing shard: exit code 1, named; with --allow-gaps written.
  const std::vector<std::string> one = {"stats", "--out", (*dir_ / "gap.txt").string(), "--merge",
                                        merge.back()};
  const CliRun gap = Run(one);
  EXPECT_EQ(gap.exit_code, 1);
  EXPECT_THAT(gap.errors,
              HasSubstr("rio10 stats: missing 1 of 2 shards: 1/2 (frames [2, 5) of 5)"));
  std::vector<std::string> allowed = one;
  allowed.push_back("--allow-gaps");
  EXPECT_EQ(Run(allowed).exit_code, 0);
}

TEST_F(VerbStatsTest, BadCommandLinesAreExitCode2) {
  const std::string out = (*dir_ / "bad.txt").string();
  for (const char* shard : {"2/2", "x", "1/0", "-1/2"}) {
    std::vector<std::string> args = Stats(out);
    args.insert(args.end(), {"--shard", shard});
    const CliRun run = Run(args);
    EXPECT_EQ(run.exit_code, 2) << shard << ": " << run.errors;
    EXPECT_THAT(run.errors, HasSubstr("--shard")) << shard;
  }
  testing::WriteTextFile(*dir_ / "some.txt", "x\n");
  const std::string some = (*dir_ / "some.txt").string();
  EXPECT_EQ(Run({"stats", "--out", out, "--merge", some, "--data", world_}).exit_code, 2);
  EXPECT_EQ(Run({"stats", "--out", out, "--merge", some, "--shard", "0/2"}).exit_code, 2);
  EXPECT_EQ(Run({"stats", "--out", out, "--merge", (*dir_ / "none.txt").string()}).exit_code, 2);
  std::vector<std::string> gaps = Stats(out);
  gaps.push_back("--allow-gaps");
  EXPECT_EQ(Run(gaps).exit_code, 2);
  const CliRun no_data = Run({"stats", "--split", "val", "--out", out});
  EXPECT_EQ(no_data.exit_code, 2);
  EXPECT_THAT(no_data.errors, HasSubstr("--data ROOT is required (or --merge SHARD... --out OUT)"));
  // Not a shard file: unusable input.
  const CliRun plain = Run({"stats", "--out", out, "--merge", some});
  EXPECT_EQ(plain.exit_code, 1);
  EXPECT_THAT(plain.errors, HasSubstr("not a shard file"));
}

}  // namespace
}  // namespace rio10
