// `rio10 sequences` and `rio10 eval --sequence-lengths` as real processes on a synthetic
// world: a method that is right (2 cm off) on three frames of four and 1 m off on the fourth
// is repaired by windows of 10 everywhere but at the sequence start, length 1 reproduces the
// plain predictions, and only the tracking's relative motion matters.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/formats/pose_file.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/json_schema_check.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using ::testing::HasSubstr;
using testing::RunRio10;

constexpr int kFrames = 24;  // one validation sequence; frames 0, 4, ..., 20 are outliers

class VerbSequencesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir("rio10-sequences");
    const CliRun synth =
        RunRio10(dir_->path(), {"synth", "--out", World(), "--scenes", "1", "--rescans", "2",
                                "--frames", std::to_string(kFrames), "--width", "64", "--quiet"});
    ASSERT_EQ(synth.exit_code, 0) << synth.errors;
    const auto truth = ReadPoseFile(*dir_ / "world.hidden" / "val_gt.txt");
    ASSERT_TRUE(truth && truth->usable());
    ASSERT_EQ(truth->records.size(), static_cast<std::size_t>(kFrames));
    std::vector<PoseRecord> predictions = truth->records, moved = truth->records;
    Pose g;  // another world for the tracking: only relative motion may matter
    g.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 2, 3).normalized()));
    g.translation = {10, -4, 2};
    for (PoseRecord& r : predictions) {
      r.world_from_cam.translation.x() += r.frame.index % 4 == 0 ? 1.0 : 0.02;
    }
    for (PoseRecord& r : moved)
      r.world_from_cam = Pose::FromMatrix(g.Matrix() * r.world_from_cam.Matrix());
    ASSERT_TRUE(WritePoseFile(*dir_ / "pred.txt", predictions));
    ASSERT_TRUE(WritePoseFile(*dir_ / "tracking.txt", moved));
  }
  static void TearDownTestSuite() { delete dir_; }

  static std::string World() { return (*dir_ / "world").string(); }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }
  static nlohmann::json Summary(const std::string& folder) {
    return nlohmann::json::parse(testing::ReadTextFile(*dir_ / folder / "summary.json"));
  }

  static testing::TempDir* dir_;
};

testing::TempDir* VerbSequencesTest::dir_ = nullptr;

TEST_F(VerbSequencesTest, LengthOneReproducesThePredictions) {
  const CliRun run = RunRio10(dir_->path(), {"sequences", "--length", "1", "--data", World(),
                                             Path("pred.txt"), "--out", Path("s1.txt")});
  ASSERT_EQ(run.exit_code, 0) << run.errors;
  EXPECT_THAT(run.output, HasSubstr("windows of 1: 24 frames refined"));
  const auto plain = ReadPoseFile(Path("pred.txt")), refined = ReadPoseFile(Path("s1.txt"));
  ASSERT_TRUE(plain && refined);
  ASSERT_EQ(refined->records.size(), plain->records.size());
  for (std::size_t i = 0; i < plain->records.size(); ++i) {
    EXPECT_EQ(refined->records[i].frame, plain->records[i].frame);
    // Reading normalises each quaternion again: equal up to its last bits.
    EXPECT_LT((refined->records[i].world_from_cam.rotation.coeffs() -
               plain->records[i].world_from_cam.rotation.coeffs())
                  .norm(),
              1e-15);
    EXPECT_EQ(refined->records[i].world_from_cam.translation,
              plain->records[i].world_from_cam.translation);
  }
}

TEST_F(VerbSequencesTest, WindowsRepairTheOutliersAndOnlyRelativeMotionMatters) {
  const CliRun gt = RunRio10(dir_->path(), {"sequences", "--length", "10", "--data", World(),
                                            Path("pred.txt"), "--out", Path("s10.txt")});
  ASSERT_EQ(gt.exit_code, 0) << gt.errors;
  const CliRun own =
      RunRio10(dir_->path(), {"sequences", "--length", "10", "--tracking", Path("tracking.txt"),
                              Path("pred.txt"), "--out", Path("s10_own.txt"), "--quiet"});
  ASSERT_EQ(own.exit_code, 0) << own.errors;
  const auto truth = ReadPoseFile(*dir_ / "world.hidden" / "val_gt.txt");
  const auto refined = ReadPoseFile(Path("s10.txt")), other = ReadPoseFile(Path("s10_own.txt"));
  ASSERT_TRUE(truth && refined && other);
  ASSERT_EQ(refined->records.size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    const Eigen::Vector3d offset = refined->records[i].world_from_cam.translation -
                                   truth->records[i].world_from_cam.translation;
    // Frame 0 sees only itself, frame 1 a tie of two singletons (the earlier, frame 0's
    // outlier, wins); every later window holds more good poses than outliers.
    EXPECT_NEAR(offset.x(), i <= 1 ? 1.0 : 0.02, 1e-6) << i;
    EXPECT_LT((other->records[i].world_from_cam.translation -
               refined->records[i].world_from_cam.translation)
                  .norm(),
              1e-6)
        << i;
  }
}

TEST_F(VerbSequencesTest, EvalAddsOneSummaryPerLength) {
  const CliRun run =
      RunRio10(dir_->path(), {"eval", "--data", World(), "--sequence-lengths", "10,1",
                              Path("pred.txt"), "--out", Path("ev"), "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.errors;
  const nlohmann::json summary = Summary("ev");
  testing::JsonSchemaChecker schemas;
  EXPECT_THAT(schemas.Check(summary, testing::SourceDir() / "schemas" / "summary.schema.json"),
              ::testing::IsEmpty());
  const nlohmann::json& lengths = summary["sequences"]["lengths"];
  ASSERT_EQ(lengths.size(), 2u);
  // A length's metrics are the summary table's; the object-aligned failures only the plain ones'.
  nlohmann::json table_metrics = summary["metrics"];
  table_metrics.erase("object_aligned_failures");
  EXPECT_EQ(lengths[0]["length"], 1);
  EXPECT_EQ(lengths[0]["source"], "refined");
  EXPECT_EQ(lengths[0]["metrics"], table_metrics);  // s = 1: the plain predictions
  EXPECT_EQ(lengths[0]["dcre"], summary["curves"]["dcre"]);
  EXPECT_EQ(lengths[1]["length"], 10);
  // 6 outliers of 24 in the plain file; frames 0 and 1 keep one in windows of 10.
  EXPECT_DOUBLE_EQ(summary["metrics"]["e_a_0.05m_5deg"].get<double>(), 18.0 / 24);
  EXPECT_DOUBLE_EQ(lengths[1]["metrics"]["e_a_0.05m_5deg"].get<double>(), 22.0 / 24);
  EXPECT_EQ(lengths[1]["blended"], 24);
  const std::string text = testing::ReadTextFile(*dir_ / "ev" / "summary.txt");
  EXPECT_THAT(text, HasSubstr("\nlength 10     24"));
  EXPECT_THAT(testing::ReadTextFile(*dir_ / "ev" / "report.html"),
              HasSubstr("\"title\":\"Sequences\""));
  // Without 1 asked for, length 1 is the plain predictions.
  const CliRun plain =
      RunRio10(dir_->path(), {"eval", "--data", World(), "--sequence-lengths", "30",
                              Path("pred.txt"), "--out", Path("ev30"), "--quiet"});
  ASSERT_EQ(plain.exit_code, 0) << plain.errors;
  const nlohmann::json s30 = Summary("ev30");
  EXPECT_EQ(s30["sequences"]["lengths"][0]["source"], "predictions");
  EXPECT_EQ(s30["sequences"]["lengths"][0]["metrics"], table_metrics);
  EXPECT_EQ(s30["sequences"]["lengths"][1]["length"], 30);
}

TEST_F(VerbSequencesTest, BadArguments) {
  EXPECT_EQ(RunRio10(dir_->path(), {"sequences", "--length", "0", "--data", World(),
                                    Path("pred.txt"), "--out", Path("x.txt")})
                .exit_code,
            2);
  const CliRun no_tracking = RunRio10(
      dir_->path(), {"sequences", "--length", "3", Path("pred.txt"), "--out", Path("x.txt")});
  EXPECT_EQ(no_tracking.exit_code, 2);
  EXPECT_THAT(no_tracking.errors, HasSubstr("--tracking"));
  EXPECT_EQ(RunRio10(dir_->path(), {"eval", "--data", World(), "--sequence-lengths", "10,0",
                                    Path("pred.txt"), "--out", Path("bad")})
                .exit_code,
            2);
  EXPECT_FALSE(fs::exists(Path("x.txt")));
}

}  // namespace
}  // namespace rio10
