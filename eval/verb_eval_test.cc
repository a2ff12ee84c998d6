// `rio10 eval` / `rio10 filters` / `rio10 pack-depth` from the command line: exit codes and
// messages that name the file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "eval/dataset.h"
#include "eval/verbs.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

int RunVerb(int (*verb)(int, char**), std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return verb(static_cast<int>(argv.size()), argv.data());
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class VerbEvalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_ / "root";
    testing::WriteTextFile(root_ / "metadata.json",
                           R"([{"train": "seq01_01", "val": "seq01_02", "test": ["seq01_03"]}])");
    testing::WriteTextFile(root_ / "intrinsics.txt", "seq01_02 756 756 270 480\n");
    for (int i = 0; i < 2; ++i) {
      const fs::path base = root_ / "seq01" / "seq01_02" / ("frame-00000" + std::to_string(i));
      Pose pose;
      pose.translation = {0.5 * i, 0, 0};
      ASSERT_TRUE(WritePoseMatrixFile(base.string() + ".pose.txt", pose));
      testing::WriteDepthPngFixture(base.string() + ".rendered.depth.png",
                                    DepthImage(54, 96, 2000));
    }
    testing::WriteTextFile(dir_ / "pred.txt",
                           "# predictions\n"
                           "seq01_02/frame-000000 1 0 0 0 0 0 0\n"
                           "seq01_02/frame-000001 1 0 0 0 0.6 0 0\n");
  }
  fs::path Depth(int i) const {
    return root_ / "seq01" / "seq01_02" /
           ("frame-00000" + std::to_string(i) + ".rendered.depth.png");
  }
  std::vector<std::string> EvalArgs() const {
    return {"eval",
            "--data",
            root_.string(),
            "--split",
            "val",
            "--quiet",
            (dir_ / "pred.txt").string(),
            "--out",
            (dir_ / "out").string()};
  }
  testing::TempDir dir_;
  fs::path root_;
};

TEST_F(VerbEvalTest, WritesOutputs) {
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 0);
  const std::string errors = ReadText(dir_ / "out" / "errors.txt");
  EXPECT_EQ(errors.substr(0, errors.find('\n')), "seq01_02/frame-000000 0 0 0");
  EXPECT_TRUE(fs::exists(dir_ / "out" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "report.html"));
}

TEST_F(VerbEvalTest, MissingDepthPngNamesTheFile) {
  fs::remove(Depth(1));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(Depth(1).string()), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "errors.txt"));  // nothing half-written
}

TEST_F(VerbEvalTest, AllZeroDepthNamesTheFile) {
  testing::WriteDepthPngFixture(Depth(0), DepthImage(54, 96, 0));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(Depth(0).string()), std::string::npos) << err;
  EXPECT_NE(err.find("no valid pixel"), std::string::npos) << err;
}

TEST_F(VerbEvalTest, ParseProblemsAreReportedByLine) {
  testing::WriteTextFile(dir_ / "pred.txt",
                         "seq01_02/frame-000000 1 0 0 0 0 0 0\nseq01_02/frame-000001 1 0 0\n");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, EvalArgs()), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("pred.txt:2: error:"), std::string::npos) << err;
}

TEST_F(VerbEvalTest, BadArgumentsExitTwo) {
  std::vector<std::string> args = EvalArgs();
  args[4] = "train";
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb(RunEval, args), 2);
  ::testing::internal::GetCapturedStderr();
}

TEST_F(VerbEvalTest, FiltersAndPackDepth) {
  testing::WriteTextFile(
      dir_ / "stats.txt",
      "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n"
      "seq01_02/frame-000000\t0.1\t0.9\t0.05\t10.0\t40.0\t3.0\t100.0\n"
      "seq01_02/frame-000001\t0.1\t0.9\t0.05\t10.0\t20.0\t3.0\t100.0\n");
  testing::WriteTextFile(dir_ / "errors.txt", "seq01_02/frame-000000 0 0 0.01\n");
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RunVerb(RunFilters, {"filters", "--stats", (dir_ / "stats.txt").string(), "--errors",
                                 (dir_ / "errors.txt").string()}),
            0);
  const std::string out = ::testing::internal::GetCapturedStdout();
  // One line per filter: name (SPEC spelling), frames, score ("-" for an empty subset).
  auto line_of = [&](const std::string& name) {
    const std::size_t at = out.find("\n" + name + " ");
    return at == std::string::npos ? std::string()
                                   : out.substr(at + 1, out.find('\n', at + 1) - at - 1);
  };
  EXPECT_THAT(line_of("well-textured"), ::testing::MatchesRegex("well-textured +1  1\\.000"));
  EXPECT_THAT(line_of("texture-less"), ::testing::MatchesRegex("texture-less +1  0\\.000"));
  EXPECT_THAT(line_of("novel poses"), ::testing::MatchesRegex("novel poses +0  -"));

  EXPECT_EQ(RunVerb(RunPackDepth, {"pack-depth", "--data", root_.string(), "--split", "val",
                                   "--out", (dir_ / "val.depth").string(), "--quiet"}),
            0);
  std::vector<std::string> args = EvalArgs();
  args.push_back("--depth-store");
  args.push_back((dir_ / "val.depth").string());
  EXPECT_EQ(RunVerb(RunEval, args), 0);
  EXPECT_EQ(ReadText(dir_ / "out" / "errors.txt").substr(0, 27), "seq01_02/frame-000000 0 0 0");
}

}  // namespace
}  // namespace rio10
