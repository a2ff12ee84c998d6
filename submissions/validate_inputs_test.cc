#include "submissions/validate_inputs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "submissions/verbs.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

int RunVerb(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return RunValidate(static_cast<int>(argv.size()), argv.data());
}

// A RIO10 tree with the val sequence seq01_02 holding frames 0 and 1.
struct SmallDataset {
  SmallDataset() {
    testing::WriteTextFile(dir / "root" / "metadata.json",
                           R"([{"train": "seq01_01", "val": "seq01_02", "test": ["seq01_03"]}])");
    for (int i = 0; i < 2; ++i) {
      Pose pose;
      pose.translation = {0.5 * i, 0, 0};
      const auto stem = "frame-00000" + std::to_string(i);
      EXPECT_TRUE(
          WritePoseMatrixFile(dir / "root" / "seq01" / "seq01_02" / (stem + ".pose.txt"), pose)
              .ok());
      testing::WriteTextFile(dir / "root" / "seq01" / "seq01_02" / (stem + ".color.jpg"), "");
    }
    testing::WriteTextFile(dir / "pred.txt", "seq01_02/frame-000000 1 0 0 0 0 0 0\n");
  }
  testing::TempDir dir;
};

TEST(ValidateInputs, DatasetFramesAreTheExpectedOnes) {
  SmallDataset data;
  Expected<Dataset> dataset = Dataset::Open(data.dir / "root");
  ASSERT_TRUE(dataset.ok()) << dataset.message();
  ValidationRequest request;
  request.dataset = &*dataset;
  request.predictions = data.dir / "pred.txt";
  const Expected<ValidationReport> report = ValidatePredictionFile(request);
  ASSERT_TRUE(report.ok()) << report.message();
  EXPECT_TRUE(report->usable);
  EXPECT_EQ(report->predicted, 1u);
  EXPECT_EQ(report->file, (data.dir / "pred.txt").string());
}

TEST(ValidateInputs, UnreadableInputsFailNamingTheFile) {
  SmallDataset data;
  ValidationRequest request;
  request.ground_truth = data.dir / "GT.txt";
  request.predictions = data.dir / "pred.txt";
  EXPECT_THAT(ValidatePredictionFile(request).message(), HasSubstr("GT.txt"));
}

// A --data folder that does not exist is a bad argument (exit 2), as in eval, pack-depth and
// baseline.
TEST(ValidateInputs, MissingDataFolderIsABadArgument) {
  SmallDataset data;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunVerb({"validate", "--split", "val", "--data", (data.dir / "nope").string(),
                     (data.dir / "pred.txt").string()}),
            2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("nope"));
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RunVerb({"validate", "--split", "val", "--data", (data.dir / "root").string(),
                     (data.dir / "pred.txt").string()}),
            0);
  EXPECT_THAT(::testing::internal::GetCapturedStdout(), HasSubstr("pred.txt"));
}

}  // namespace
}  // namespace rio10
