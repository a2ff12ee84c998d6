#include "eval/baselines/baseline_run.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "eval/baselines/baseline_retrieval.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "eval/synth/synth_dataset.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 1e9 : v[v.size() / 2];
}

// A small world at a quarter of the area of the real images: enough texture for ORB.
class BaselineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("rio10-baseline");
    SynthOptions o;
    o.root = dir_->path() / "world";
    o.scenes = 1;
    o.rescans = 2;
    o.frames = 40;
    o.seed = 3;
    o.width_px = 270;
    o.height_px = 480;
    o.quiet = true;
    const auto summary = GenerateSynthDataset(o);
    ASSERT_TRUE(summary) << summary.message();
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path root() { return dir_->path() / "world"; }
  // dt of each prediction against the validation poses.
  static std::vector<double> TranslationErrors(const Dataset& dataset,
                                               const std::vector<PoseRecord>& predictions) {
    std::vector<double> dt;
    for (const PoseRecord& r : predictions) {
      const auto truth = ReadPoseMatrixFile(dataset.PosePath(r.frame));
      if (truth) dt.push_back((truth->translation - r.world_from_cam.translation).norm());
    }
    return dt;
  }
  static TempDir* dir_;
};
TempDir* BaselineTest::dir_ = nullptr;

TEST_F(BaselineTest, RetrievalPredictsEveryFrameNearTheTruth) {
  const auto dataset = Dataset::Open(root());
  ASSERT_TRUE(dataset) << dataset.message();
  for (const int k : {1, 3}) {
    BaselineOptions options;
    options.method = BaselineMethod::kRetrieval;
    options.top_k = k;
    const auto result = LocalizeSplit(*dataset, options);
    ASSERT_TRUE(result) << result.message();
    EXPECT_EQ(result->queries, 40u);
    ASSERT_EQ(result->predictions.size(), 40u);
    const std::vector<double> dt = TranslationErrors(*dataset, result->predictions);
    // Nearest training views lie on a loop through the same room: within a metre or so.
    EXPECT_LT(Median(dt), 1.0) << "top-" << k;
    // The written file parses and names val frames.
    const fs::path out = dir_->path() / ("retrieval" + std::to_string(k) + ".txt");
    ASSERT_TRUE(WritePoseFile(out, result->predictions));
    const auto file = ReadPoseFile(out);
    ASSERT_TRUE(file && file->usable());
    EXPECT_EQ(file->records.front().frame.ToString(), "seq01_02/frame-000000");
  }
}

TEST_F(BaselineTest, PnpIsAccurateOnValidation) {
  const auto dataset = Dataset::Open(root());
  ASSERT_TRUE(dataset);
  BaselineOptions options;
  options.method = BaselineMethod::kPnp;
  const auto result = LocalizeSplit(*dataset, options);
  ASSERT_TRUE(result) << result.message();
  // The synthetic route has texture-less, novel and changed views on purpose (about 40 % of
  // the frames, docs/SYNTHETIC.md); PnP needs features there and gives no prediction.
  EXPECT_GE(result->predictions.size(), 16u) << "the other validation frames localise";
  const std::vector<double> dt = TranslationErrors(*dataset, result->predictions);
  EXPECT_LT(Median(dt), 0.1);
}

TEST_F(BaselineTest, TestSplitNeedsNoGroundTruth) {
  const auto dataset = Dataset::Open(root());
  ASSERT_TRUE(dataset);
  BaselineOptions options;
  options.split = Split::kTest;
  const auto result = LocalizeSplit(*dataset, options);
  ASSERT_TRUE(result) << result.message();
  EXPECT_EQ(result->predictions.size(), 40u);
  EXPECT_EQ(result->predictions.front().frame.sequence.scan, 3);
}

TEST(BaselineRetrieval, TinyImageDescriptorIsUnitLengthAndBrightnessInvariant) {
  ColorImage image(48, 64);
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 48; ++c)
      image.at(c, r) = {static_cast<std::uint8_t>(c * 4), 50, static_cast<std::uint8_t>(r * 3)};
  }
  ColorImage brighter = image;
  for (Rgb8& p : brighter.pixels)
    p = {static_cast<std::uint8_t>(p.r + 20), static_cast<std::uint8_t>(p.g + 20),
         static_cast<std::uint8_t>(p.b + 20)};
  const std::vector<float> a = TinyImageDescriptor(image), b = TinyImageDescriptor(brighter);
  ASSERT_EQ(a.size(), static_cast<std::size_t>(kTinyImageWidthPx * kTinyImageHeightPx));
  double norm = 0, dot = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    norm += a[i] * a[i];
    dot += a[i] * b[i];
  }
  EXPECT_NEAR(norm, 1.0, 1e-5);
  EXPECT_NEAR(dot, 1.0, 1e-3);  // an offset in brightness is removed by the mean
}

TEST(BaselineRetrieval, AveragePosesOfSymmetricPairIsTheMiddle) {
  Pose a, b;
  a.translation = {1, 0, 0};
  b.translation = {3, 2, 0};
  a.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  b.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  b.rotation.coeffs() *= -1;  // the same rotation, the other sign: must not matter
  const Pose m = AveragePoses({a, b}, {1.0, 1.0});
  EXPECT_NEAR((m.translation - Eigen::Vector3d(2, 1, 0)).norm(), 0, 1e-12);
  const double angle = Eigen::AngleAxisd(m.rotation).angle() *
                       (Eigen::AngleAxisd(m.rotation).axis().z() > 0 ? 1 : -1);
  EXPECT_NEAR(angle, 0.4, 1e-9);
  const Pose w = AveragePoses({a, b}, {1.0, 0.0});
  EXPECT_NEAR(w.rotation.angularDistance(a.rotation), 0, 1e-9);
}

}  // namespace
}  // namespace rio10
