#include "eval/dataset/ground_truth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

class GroundTruthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world_ = testing::WriteTestWorld(dir_.path());
    dataset_ = Dataset::Open(world_.data).value();
  }
  std::filesystem::path Write(const std::string& name, const std::string& text) {
    testing::WriteTextFile(dir_ / name, text);
    return dir_ / name;
  }
  testing::TempDir dir_;
  testing::TestWorld world_;
  std::optional<Dataset> dataset_;
};

TEST_F(GroundTruthTest, ValFromPoseTxtFilesSortedByFrame) {
  const auto truth = LoadGroundTruth(*dataset_, Split::kVal, std::nullopt);
  ASSERT_TRUE(truth.ok()) << truth.message();
  ASSERT_EQ(truth->size(), world_.val_frames.size());
  for (std::size_t i = 0; i < truth->size(); ++i) {
    EXPECT_EQ((*truth)[i].frame.ToString(), world_.val_frames[i]);
    EXPECT_NEAR((*truth)[i].world_from_cam.translation.x(), 0.5 * static_cast<double>(i), 1e-12);
  }
}

TEST_F(GroundTruthTest, TestWithoutFileSaysThePosesAreHidden) {
  const auto truth = LoadGroundTruth(*dataset_, Split::kTest, std::nullopt);
  ASSERT_FALSE(truth.ok());
  EXPECT_THAT(truth.message(), HasSubstr("pass it with --ground-truth"));
}

TEST_F(GroundTruthTest, FileKeepsOnlyTheSplitsSequences) {
  // The hidden test file plus one val line: the val line is not part of the test split.
  const auto file = Write("mixed.txt", testing::PoseLine(world_.val_frames[0], 1, 2, 3) +
                                           testing::TestPrediction(world_));
  const auto truth = LoadGroundTruth(*dataset_, Split::kTest, file);
  ASSERT_TRUE(truth.ok()) << truth.message();
  ASSERT_EQ(truth->size(), world_.test_frames.size());
  EXPECT_EQ(truth->front().frame.ToString(), world_.test_frames[0]);
  const auto hidden = LoadGroundTruth(*dataset_, Split::kTest, world_.hidden / "test_gt.txt");
  ASSERT_TRUE(hidden.ok()) << hidden.message();
  EXPECT_NEAR((*hidden)[1].world_from_cam.translation.x(), world_.test_centres[1][0], 1e-9);
}

TEST_F(GroundTruthTest, NonFinitePoseOfTheSplitIsAnErrorNamingItsLine) {
  const std::string nan_line = world_.val_frames[1] + " 1 0 0 0 nan 0 0\n";
  const auto file = Write("nan.txt", testing::PoseLine(world_.val_frames[0], 0, 0, 0) + nan_line);
  const auto truth = LoadGroundTruth(*dataset_, Split::kVal, file);
  ASSERT_FALSE(truth.ok());
  EXPECT_THAT(truth.message(), HasSubstr("nan.txt:2: error: ground-truth pose of " +
                                         world_.val_frames[1] + " holds NaN or Inf"));
  // The same line in another split's sequence does not concern the val split.
  const std::string other = world_.test_frames[0] + " 1 0 0 0 nan 0 0\n";
  const auto ok = LoadGroundTruth(
      *dataset_, Split::kVal,
      Write("other.txt", testing::PoseLine(world_.val_frames[0], 0, 0, 0) + other));
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_EQ(ok->size(), 1u);
}

TEST_F(GroundTruthTest, ParseErrorsAreListedWithTheirLines) {
  const auto file = Write("broken.txt", testing::PoseLine(world_.val_frames[0], 0, 0, 0) +
                                            world_.val_frames[1] + " 1 0 0\n");
  const auto truth = LoadGroundTruth(*dataset_, Split::kVal, file);
  ASSERT_FALSE(truth.ok());
  EXPECT_THAT(truth.message(), HasSubstr("the ground-truth file has 1 error(s)"));
  EXPECT_THAT(truth.message(), HasSubstr("broken.txt:2: error:"));
}

TEST_F(GroundTruthTest, NoFrameOfTheSplitIsAnError) {
  const auto file = Write("val_only.txt", testing::ValPrediction(world_, 0));
  const auto truth = LoadGroundTruth(*dataset_, Split::kTest, file);
  ASSERT_FALSE(truth.ok());
  EXPECT_THAT(truth.message(), HasSubstr("holds no frame of the test split"));
}

TEST_F(GroundTruthTest, PoseTxtSampleSkipsFramesWithoutPoses) {
  std::vector<FrameId> frames;
  frames.push_back(ParseFrameId(world_.val_frames[2]).value());
  frames.push_back(ParseFrameId(world_.test_frames[0]).value());  // no pose.txt: hidden
  const auto skipped = ReadGroundTruthPoses(*dataset_, frames, MissingPose::kSkip);
  ASSERT_TRUE(skipped.ok()) << skipped.message();
  ASSERT_EQ(skipped->size(), 1u);
  EXPECT_EQ(skipped->front().frame.ToString(), world_.val_frames[2]);
  EXPECT_FALSE(ReadGroundTruthPoses(*dataset_, frames, MissingPose::kError).ok());
}

}  // namespace
}  // namespace rio10
