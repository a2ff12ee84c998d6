#include "eval/scoring/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "metrics/base/file_io.h"
#include "eval/dataset/depth_store.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 54, kHeight = 96;  // a tenth of 540 x 960: intrinsics scale by 0.1
constexpr double kFx540 = 756.0;

FrameId Frame(int index) { return FrameId{{1, 2}, index}; }

Pose At(double x, double y, double z) {
  Pose pose;
  pose.translation = {x, y, z};
  return pose;
}

// One scene: seq01_01 trains, seq01_02 validates (3 frames, a fronto-parallel plane at 2 m
// seen by cameras along x), seq01_03 tests.
class EvaluateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_ / "root";
    testing::WriteTextFile(root_ / "metadata.json",
                           R"([{"train": "seq01_01", "val": "seq01_02", "test": ["seq01_03"]}])");
    testing::WriteTextFile(root_ / "intrinsics.txt",
                           "seq01_01 756 756 270 480\nseq01_02 756 756 270 480\n"
                           "seq01_03 756 756 270 480\n");
    for (int i = 0; i < 3; ++i) {
      truth_.push_back(At(0.5 * i, 0, 0));
      ASSERT_TRUE(WritePoseMatrixFile(Path(Frame(i), ".pose.txt"), truth_.back()));
      testing::WriteDepthPngFixture(Path(Frame(i), ".rendered.depth.png"),
                                    DepthImage(kWidth, kHeight, 2000));
    }
    auto dataset = Dataset::Open(root_);
    ASSERT_TRUE(dataset.ok()) << dataset.message();
    dataset_ = std::move(*dataset);
  }

  fs::path Path(const FrameId& frame, const std::string& suffix) const {
    return root_ / "seq01" / frame.sequence.ToString() / (frame.FileStem() + suffix);
  }

  // Frame 0 exact, frame 1 off by 0.1 m along x, frame 2 missing, one frame of another scene.
  PoseFile Predictions() const {
    PoseFile file;
    file.name = "pred.txt";
    file.records.push_back({Frame(0), truth_[0], 0.9, 1});
    file.records.push_back({Frame(1), At(0.5 + 0.1, 0, 0), 0.5, 2});
    file.records.push_back({FrameId{{5, 2}, 0}, Pose{}, 0.1, 3});
    file.has_confidence = true;
    return file;
  }

  static double ShiftDcre() {
    // fx * b / Z over the diagonal of the 54 x 96 map, fx scaled by 54 / 540.
    return (kFx540 * 0.1) * 0.1 / 2.0 / std::sqrt(kWidth * kWidth + kHeight * kHeight);
  }

  void ExpectHandValues(const EvaluationResult& r) {
    ASSERT_EQ(r.errors.size(), 2u);
    EXPECT_EQ(r.errors[0].frame, Frame(0));
    EXPECT_NEAR(r.errors[0].dt_m, 0.0, 1e-15);
    EXPECT_NEAR(r.errors[0].dr_deg, 0.0, 1e-12);
    EXPECT_NEAR(r.errors[0].dcre, 0.0, 1e-12);
    EXPECT_EQ(r.errors[1].frame, Frame(1));
    EXPECT_NEAR(r.errors[1].dt_m, 0.1, 1e-12);
    EXPECT_NEAR(r.errors[1].dcre, ShiftDcre(), 1e-12);
    const auto& frames = r.summary["frames"];
    EXPECT_EQ(frames["ground_truth"], 3);
    EXPECT_EQ(frames["predicted"], 2);
    EXPECT_EQ(frames["missing"], 1);
    EXPECT_EQ(frames["ignored_unknown"], 1);
    const auto& m = r.summary["metrics"];
    EXPECT_DOUBLE_EQ(m["e_a_0.05m_5deg"].get<double>(), 1.0 / 3);
    EXPECT_DOUBLE_EQ(m["e_f_0.05"].get<double>(), 2.0 / 3);
    EXPECT_DOUBLE_EQ(m["na"].get<double>(), 1.0 / 3);
    EXPECT_NEAR(m["median_dt_m"].get<double>(), 0.05, 1e-12);
    EXPECT_EQ(r.summary["per_scene"].size(), 1u);
    EXPECT_EQ(r.summary["per_scene"][0]["scene"], "seq01");
  }

  testing::TempDir dir_;
  fs::path root_;
  std::vector<Pose> truth_;
  Dataset dataset_ = *Dataset::Open(fs::temp_directory_path());
};

TEST_F(EvaluateTest, ScoresFromDepthPngs) {
  const auto result = Evaluate(dataset_, Predictions(), EvaluateOptions{});
  ASSERT_TRUE(result.ok()) << result.message();
  ExpectHandValues(*result);
  ASSERT_TRUE(result->summary["confidence"].is_object());
  // Confidence 0.9 correct, 0.5 wrong: recall 1/3 then 2/3, precision 1 then 1/2.
  EXPECT_NEAR(result->summary["confidence"]["auc"].get<double>(), 1.0 / 3 + 1.0 / 3 * 0.5, 1e-12);
  EXPECT_TRUE(result->summary["filters"].is_null());
}

TEST_F(EvaluateTest, GroundTruthFromPoseFileAndDepthStore) {
  std::vector<PoseRecord> records;
  for (int i = 0; i < 3; ++i) records.push_back({Frame(i), truth_[i], std::nullopt, i + 1});
  records.push_back({FrameId{{1, 3}, 0}, Pose{}, std::nullopt, 4});  // test frame: not in val
  ASSERT_TRUE(WritePoseFile(dir_ / "gt.txt", records));
  PackDepthOptions pack;
  auto packed = PackDepthStore(dataset_, pack, dir_ / "val.depth");
  ASSERT_TRUE(packed.ok()) << packed.message();
  EXPECT_EQ(packed->frames, 3u);
  EvaluateOptions options;
  options.ground_truth_file = dir_ / "gt.txt";
  options.depth_store = dir_ / "val.depth";
  options.threads = 2;
  const auto result = Evaluate(dataset_, Predictions(), options);
  ASSERT_TRUE(result.ok()) << result.message();
  ExpectHandValues(*result);
}

TEST_F(EvaluateTest, NonFiniteGroundTruthPoseIsAnErrorNamingTheLine) {
  std::string text;
  for (int i = 0; i < 3; ++i) text += Frame(i).ToString() + " 1 0 0 0 0.5 0 0\n";
  text += Frame(3).ToString() + " 1 0 0 0 nan 0 0\n";
  ASSERT_TRUE(WriteFileAtomically(dir_ / "gt_nan.txt", text).ok());
  EvaluateOptions options;
  options.ground_truth_file = dir_ / "gt_nan.txt";
  const auto result = Evaluate(dataset_, Predictions(), options);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.message().find("gt_nan.txt:4:"), std::string::npos) << result.message();
  EXPECT_NE(result.message().find("NaN or Inf"), std::string::npos) << result.message();
}

TEST_F(EvaluateTest, BadStatsFileFailsBeforeScoring) {
  ASSERT_TRUE(WriteFileAtomically(dir_ / "stats.txt", "not a stats header\n").ok());
  EvaluateOptions options;
  options.stats_file = dir_ / "stats.txt";
  const auto result = Evaluate(dataset_, Predictions(), options);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.message().find("stats.txt"), std::string::npos) << result.message();
}

TEST_F(EvaluateTest, DepthStoreOfAnotherSplitIsAnError) {
  ASSERT_TRUE(WriteDepthStore(dir_ / "test.depth", Split::kTest, {FrameId{{1, 3}, 0}},
                              {DepthImage(kWidth, kHeight, 1000)}));
  EvaluateOptions options;
  options.depth_store = dir_ / "test.depth";
  const auto result = Evaluate(dataset_, Predictions(), options);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.message().find("holds the test split"), std::string::npos);
  // A store of the right split lacking a frame.
  ASSERT_TRUE(WriteDepthStore(dir_ / "val.depth", Split::kVal, {Frame(0)},
                              {DepthImage(kWidth, kHeight, 2000)}));
  options.depth_store = dir_ / "val.depth";
  const auto missing = Evaluate(dataset_, Predictions(), options);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("seq01_02/frame-000001 is not in the depth store"),
            std::string::npos);
}

TEST_F(EvaluateTest, MissingDepthPngIsAnErrorNamingTheFile) {
  fs::remove(Path(Frame(1), ".rendered.depth.png"));
  const auto result = Evaluate(dataset_, Predictions(), EvaluateOptions{});
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.message().find("frame-000001.rendered.depth.png"), std::string::npos)
      << result.message();
}

TEST_F(EvaluateTest, AllZeroDepthIsAnErrorNotAScore) {
  testing::WriteDepthPngFixture(Path(Frame(0), ".rendered.depth.png"),
                                DepthImage(kWidth, kHeight, 0));
  const auto result = Evaluate(dataset_, Predictions(), EvaluateOptions{});
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.message().find("frame-000000.rendered.depth.png"), std::string::npos);
  EXPECT_NE(result.message().find("no valid pixel"), std::string::npos);
}

TEST_F(EvaluateTest, NonFiniteCountsAsNotPredictedAndNoMatchIsAnError) {
  PoseFile file = Predictions();
  file.non_finite.push_back({Frame(2), Pose{}, std::nullopt, 4});
  const auto result = Evaluate(dataset_, file, EvaluateOptions{});
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->summary["frames"]["non_finite"], 1);
  EXPECT_EQ(result->summary["frames"]["predicted"], 2);
  PoseFile foreign;
  foreign.name = "foreign.txt";
  foreign.records.push_back({FrameId{{5, 2}, 0}, Pose{}, std::nullopt, 1});
  const auto none = Evaluate(dataset_, foreign, EvaluateOptions{});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("no prediction matches"), std::string::npos);
}

TEST_F(EvaluateTest, StatsAddFiltersAndOutputsAreWritten) {
  testing::WriteTextFile(
      dir_ / "stats.txt",
      "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n"
      "seq01_02/frame-000000\t0.1\t0.9\t0.05\t10.0\t40.0\t3.0\t100.0\n"
      "seq01_02/frame-000001\t0.1\t0.9\t0.05\t10.0\t20.0\t3.0\t100.0\n"
      "seq01_02/frame-000002\t0.1\t0.9\t0.05\t10.0\t40.0\t3.0\t100.0\n");
  EvaluateOptions options;
  options.stats_file = dir_ / "stats.txt";
  const auto result = Evaluate(dataset_, Predictions(), options);
  ASSERT_TRUE(result.ok()) << result.message();
  const auto& filters = result->summary["filters"];
  ASSERT_EQ(filters.size(), 9u);
  EXPECT_EQ(filters[0]["name"], "well-textured");
  EXPECT_EQ(filters[0]["frames"], 2);                           // frames 0 and 2
  EXPECT_DOUBLE_EQ(filters[0]["e_f_0.15"].get<double>(), 0.5);  // frame 2 not predicted
  EXPECT_EQ(filters[1]["frames"], 1);                           // texture-less: frame 1
  EXPECT_DOUBLE_EQ(filters[1]["e_f_0.15"].get<double>(), 1.0);
  EXPECT_EQ(result->summary["change_correlation"].size(), 4u);
  EXPECT_NE(result->summary_text.find("well-textured"), std::string::npos);

  const fs::path out = dir_ / "out";
  ASSERT_TRUE(WriteEvaluationOutputs(*result, out));
  const std::string errors = testing::ReadTextFile(out / "errors.txt");
  EXPECT_EQ(errors.substr(0, errors.find('\n')), "seq01_02/frame-000000 0 0 0");
  const auto read_back = ReadErrorsFile(out / "errors.txt");
  ASSERT_TRUE(read_back.ok()) << read_back.message();
  ASSERT_EQ(read_back->size(), 2u);
  EXPECT_DOUBLE_EQ((*read_back)[1].dcre, result->errors[1].dcre);
  ASSERT_TRUE(WriteFileAtomically(dir_ / "headed.txt", "frame dt dr dcre\n" + errors).ok());
  const auto headed = ReadErrorsFile(dir_ / "headed.txt");
  ASSERT_TRUE(headed.ok()) << headed.message();
  EXPECT_EQ(headed->size(), 2u);
  ASSERT_TRUE(WriteFileAtomically(dir_ / "late_header.txt", errors + "frame dt dr dcre\n").ok());
  EXPECT_FALSE(ReadErrorsFile(dir_ / "late_header.txt").ok());
  EXPECT_EQ(nlohmann::json::parse(testing::ReadTextFile(out / "summary.json")), result->summary);
  EXPECT_NE(testing::ReadTextFile(out / "summary.txt").find("e_f(.15)"), std::string::npos);
  EXPECT_NE(testing::ReadTextFile(out / "report.html").find("<html"), std::string::npos);
}

}  // namespace
}  // namespace rio10
