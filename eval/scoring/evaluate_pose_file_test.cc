// `rio10 eval` as a library call on a tiny dataset on disk: the convention hints (inverted poses,
// quaternion order) reach stderr and summary.json, and the file is scored all the same.
#include "eval/scoring/evaluate_pose_file.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

namespace rio10 {
namespace {

using testing::PoseMistake;

class EvaluatePoseFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world_ = testing::WriteTestWorld(dir_.path(), 6);
    Expected<Dataset> dataset = Dataset::Open(world_.data);
    ASSERT_TRUE(dataset.ok()) << dataset.message();
    dataset_.emplace(std::move(*dataset));
  }

  // Evaluates `text`; returns stderr and leaves summary.json in `summary_`.
  std::string Evaluate(const std::string& text, Split split) {
    const std::filesystem::path file = dir_ / "pred.txt";
    testing::WriteTextFile(file, text);
    EvaluateOptions options;
    options.split = split;
    if (split == Split::kTest) options.ground_truth_file = world_.hidden / "test_gt.txt";
    ::testing::internal::CaptureStderr();
    Expected<EvaluationResult> result =
        EvaluatePoseFileToFolder(*dataset_, file, {}, options, dir_ / "out");
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_TRUE(result.ok()) << result.message();
    summary_ = nlohmann::json::parse(testing::ReadTextFile(dir_ / "out" / "summary.json"));
    return err;
  }

  std::vector<std::string> Codes() const {
    std::vector<std::string> codes;
    for (const auto& w : summary_["warnings"]) codes.push_back(w["code"].get<std::string>());
    return codes;
  }

  testing::TempDir dir_;
  testing::TestWorld world_;
  std::optional<Dataset> dataset_;
  nlohmann::json summary_;
};

TEST_F(EvaluatePoseFileTest, QuaternionsInXyzwOrderAreScoredWithAHint) {
  const std::string err =
      Evaluate(testing::ValGroundTruthWith(world_, PoseMistake::kXyzwQuaternion), Split::kVal);
  EXPECT_NE(err.find("rio10 eval: warning: pred.txt: the quaternions look written as qx qy qz qw"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("[quaternion-order]\n  hint: write the columns as"), std::string::npos);
  EXPECT_EQ(Codes(), std::vector<std::string>{"quaternion-order"});
  EXPECT_EQ(summary_["frames"]["predicted"], 6);  // a hint, not a refusal
}

TEST_F(EvaluatePoseFileTest, WorldToCameraPosesAreScoredWithAHint) {
  const std::string err =
      Evaluate(testing::ValGroundTruthWith(world_, PoseMistake::kWorldToCamera), Split::kVal);
  EXPECT_NE(err.find("the poses look inverted: median translation error"), std::string::npos)
      << err;
  EXPECT_NE(err.find("--convention world-to-camera"), std::string::npos);
  EXPECT_EQ(Codes(), std::vector<std::string>{"inverted-poses"});
}

TEST_F(EvaluatePoseFileTest, CorrectFilesRaiseNothing) {
  const std::string err = Evaluate(testing::ValPrediction(world_, 0.0), Split::kVal);
  EXPECT_EQ(err.find("warning"), std::string::npos) << err;
  ASSERT_TRUE(summary_["warnings"].is_array());
  EXPECT_TRUE(summary_["warnings"].empty());
}

TEST_F(EvaluatePoseFileTest, TestGroundTruthFileGivesTheHintToo) {
  const std::string err =
      Evaluate(testing::TestGroundTruthWith(world_, PoseMistake::kXyzwQuaternion), Split::kTest);
  EXPECT_EQ(Codes(), std::vector<std::string>{"quaternion-order"});
  EXPECT_NE(err.find("[quaternion-order]"), std::string::npos) << err;
}

}  // namespace
}  // namespace rio10
