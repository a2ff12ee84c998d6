// Progress that reaches logs: with stderr redirected to a file (a log, as under nohup or in a
// cluster job) the long verbs print plain progress lines and a final line; nothing with
// --quiet. Real `rio10` processes on a tiny synthetic world and the tiny test world.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>
#include <string>
#include <vector>

#include "tests/testing/fixture_files.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

namespace rio10 {
namespace {

using testing::CliRun;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunRio10;

class ProgressLogTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ::setenv("RIO10_PROGRESS_INTERVAL_S", "0", 1);  // a plain line per frame: no timing in tests
    dir_ = new testing::TempDir("rio10-progress");
    world_ = (*dir_ / "world").string();
    const CliRun synth =
        RunRio10(dir_->path(), {"synth", "--out", world_, "--scenes", "1", "--rescans", "2",
                                "--frames", "4", "--width", "64"});
    synth_errors_ = new std::string(synth.errors);
    ASSERT_EQ(synth.exit_code, 0) << synth.errors;
    test_world_ = testing::WriteTestWorld(dir_->path() / "tiny");
    testing::WriteTextFile(*dir_ / "pred.txt", testing::ValPrediction(test_world_, 0.01));
  }
  static void TearDownTestSuite() {
    delete synth_errors_;
    delete dir_;
    ::unsetenv("RIO10_PROGRESS_INTERVAL_S");
  }

  // Runs `args` and then `args --quiet`: the first prints plain lines of `label` (no carriage
  // return, no terminal escape) and a final line, the second none.
  static void ExpectPlainProgress(const std::string& label, std::vector<std::string> args) {
    const CliRun run = RunRio10(dir_->path(), args);
    ASSERT_EQ(run.exit_code, 0) << run.errors;
    ExpectPlainLines(label, run.errors);
    args.push_back("--quiet");
    const CliRun quiet = RunRio10(dir_->path(), args);
    ASSERT_EQ(quiet.exit_code, 0) << quiet.errors;
    EXPECT_THAT(quiet.errors, Not(HasSubstr("frames/s"))) << quiet.errors;
  }

  static void ExpectPlainLines(const std::string& label, const std::string& errors) {
    const std::regex line("(^|\n)" + label + R"(: \d+/\d+ frames \([0-9.]+%\), [0-9.]+ frames/s)");
    EXPECT_TRUE(std::regex_search(errors, line)) << errors;
    EXPECT_THAT(errors, HasSubstr("done in")) << errors;
    EXPECT_THAT(errors, Not(HasSubstr("\r"))) << "a live line in a log: " << errors;
    EXPECT_THAT(errors, Not(HasSubstr("\033[K")));
  }

  static testing::TempDir* dir_;
  static std::string world_;
  static std::string* synth_errors_;
  static testing::TestWorld test_world_;
};

testing::TempDir* ProgressLogTest::dir_ = nullptr;
std::string ProgressLogTest::world_;
std::string* ProgressLogTest::synth_errors_ = nullptr;
testing::TestWorld ProgressLogTest::test_world_;

TEST_F(ProgressLogTest, Synth) {
  ExpectPlainLines("synth", *synth_errors_);
  const CliRun quiet =
      RunRio10(dir_->path(), {"synth", "--out", (*dir_ / "quiet").string(), "--scenes", "1",
                              "--rescans", "2", "--frames", "2", "--width", "32", "--quiet"});
  ASSERT_EQ(quiet.exit_code, 0) << quiet.errors;
  EXPECT_THAT(quiet.errors, Not(HasSubstr("frames/s"))) << quiet.errors;
}

TEST_F(ProgressLogTest, Stats) {
  ExpectPlainProgress("stats", {"stats", "--data", world_, "--split", "val", "--out",
                                (*dir_ / "stats.txt").string()});
}

TEST_F(ProgressLogTest, Render) {
  ExpectPlainProgress("render", {"render", "--mesh", world_ + "/models/seq01_01/mesh.obj",
                                 "--sequence", world_ + "/seq01/seq01_02", "--width", "32",
                                 "--height", "56", "--out", (*dir_ / "render").string()});
}

TEST_F(ProgressLogTest, PackDepth) {
  ExpectPlainProgress("pack-depth", {"pack-depth", "--data", world_, "--split", "val", "--out",
                                     (*dir_ / "depth.store").string()});
}

TEST_F(ProgressLogTest, Eval) {
  ExpectPlainProgress("eval", {"eval", "--data", test_world_.data.string(), "--out",
                               (*dir_ / "eval").string(), (*dir_ / "pred.txt").string()});
}

}  // namespace
}  // namespace rio10
