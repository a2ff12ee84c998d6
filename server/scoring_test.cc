// The leaderboard's scorer against the offline evaluator on the same world and file: the
// stored errors text is `rio10 eval`'s errors.txt byte for byte.
#include "server/scoring.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "eval/formats/object_annotations_io.h"
#include "eval/synth/synth_dataset.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

namespace rio10 {
namespace {

// The leaderboard's scorer on a val upload of `contents`, as a worker would run it.
Expected<JobResult> ScoreVal(const testing::TestWorld& world, const std::string& contents) {
  ScoringConfig config;
  config.data_root = world.data;
  config.hidden_gt_dir = world.hidden;
  config.quiet = true;
  const Expected<Scorer> scorer = MakeEvaluationScorer(config);
  if (!scorer.ok()) return scorer.error();
  ClaimedJob job;
  job.submission_id = 1;
  job.split = "val";
  job.file_name = "PRED.txt";
  return (*scorer)(job, contents);
}

TEST(Scoring, ErrorsTextIsTheErrorsFileOfRio10Eval) {
  testing::TempDir dir;
  const testing::TestWorld world = testing::WriteTestWorld(dir.path());
  const std::string contents = testing::ValPrediction(world, 0.0123456789012345);

  const Expected<JobResult> served = ScoreVal(world, contents);
  ASSERT_TRUE(served.ok()) << served.message();

  const Dataset dataset = Dataset::Open(world.data).value();
  EvaluateOptions options;
  options.split = Split::kVal;
  const Expected<EvaluationResult> offline =
      Evaluate(dataset, ParsePoseFile(contents, "PRED.txt"), options);
  ASSERT_TRUE(offline.ok()) << offline.message();
  ASSERT_TRUE(WriteEvaluationOutputs(*offline, dir / "out").ok());
  const std::string errors_txt = testing::ReadTextFile(dir / "out" / "errors.txt");
  ASSERT_FALSE(errors_txt.empty());
  EXPECT_EQ(served->errors_text.value_or(""), errors_txt);
  // The world can tell the two: nine significant digits give other bytes here.
  std::string nine_digits;
  for (const FrameErrors& e : offline->errors) {
    char line[160];
    std::snprintf(line, sizeof(line), "%s %.9g %.9g %.9g\n", e.frame.ToString().c_str(), e.dt_m,
                  e.dr_deg, e.dcre);
    nine_digits += line;
  }
  EXPECT_NE(nine_digits, errors_txt);
}

// The hidden folder's path used to appear in public summaries (summary.stats.file).
TEST(Scoring, PublicSummariesNameNoServerPath) {
  testing::TempDir dir;
  const testing::TestWorld world = testing::WriteTestWorld(dir.path());
  std::string stats =
      "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n";
  for (const std::string& frame : world.val_frames) {
    stats += frame + "\t0.1\t0.9\t0.0\t5.0\t40.0\t1.0\t100.0\n";
  }
  testing::WriteTextFile(world.hidden / "stats.txt", stats);
  const Expected<JobResult> served = ScoreVal(world, testing::ValPrediction(world, 0.01));
  ASSERT_TRUE(served.ok()) << served.message();
  EXPECT_NE(served->summary_json.find("\"stats.txt\""), std::string::npos) << served->summary_json;
  EXPECT_EQ(served->summary_json.find(world.hidden.string()), std::string::npos)
      << served->summary_json;
}

// The test split carries no instance images: the leaderboard renders them from labels.ply, so
// its object-aligned figure is given (`rio10 eval` on the same job reports not available).
TEST(Scoring, TestJobsRenderTheInstanceImagesOfTheObjectAlignedFailures) {
  testing::TempDir dir;
  SynthOptions synth;
  synth.root = dir / "world";
  synth.scenes = 1;
  synth.rescans = 2;
  synth.frames = 12;
  synth.width_px = 108;
  synth.quiet = true;
  ASSERT_TRUE(GenerateSynthDataset(synth));
  const auto annotations = ReadObjectAnnotations(synth.root / "3RScan.json");
  ASSERT_TRUE(annotations) << annotations.message();
  std::size_t moved = 0;  // else no frame would need an instance image
  for (const SceneAnnotation& scene : annotations->scenes) {
    for (const RescanAnnotation& rescan : scene.rescans) {
      if (rescan.id == "seq01_03") moved += rescan.rigid.size();
    }
  }
  ASSERT_GT(moved, 0u);
  ScoringConfig config;
  config.data_root = synth.root;
  config.hidden_gt_dir = SynthHiddenGtDir(synth);
  config.test_release.min_frames = 1;
  config.quiet = true;
  const Expected<Scorer> scorer = MakeEvaluationScorer(config);
  ASSERT_TRUE(scorer.ok()) << scorer.message();
  const PoseFile truth =
      ParsePoseFile(testing::ReadTextFile(config.hidden_gt_dir / "test_gt.txt"), "test_gt.txt");
  std::string contents;
  for (const PoseRecord& g : truth.records) {  // 1 m off: every frame fails globally
    const Eigen::Quaterniond& q = g.world_from_cam.rotation;
    const Eigen::Vector3d& t = g.world_from_cam.translation;
    char line[256];
    std::snprintf(line, sizeof line, "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  g.frame.ToString().c_str(), q.w(), q.x(), q.y(), q.z(), t.x() + 1.0, t.y(),
                  t.z());
    contents += line;
  }
  ASSERT_FALSE(contents.empty());
  ClaimedJob job;
  job.submission_id = 1;
  job.split = "test";
  job.file_name = "PRED.txt";
  const Expected<JobResult> served = (*scorer)(job, contents);
  ASSERT_TRUE(served.ok()) << served.message();
  const nlohmann::json block = nlohmann::json::parse(served->summary_json)["object_aligned"];
  EXPECT_TRUE(block["not_available"].is_null()) << block.dump(1);
  EXPECT_TRUE(block["count"].is_number_integer()) << block.dump(1);
}

}  // namespace
}  // namespace rio10
