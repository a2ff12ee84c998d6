// The leaderboard's scorer against the offline evaluator on the same world and file: the
// stored errors text is `rio10 eval`'s errors.txt byte for byte.
#include "server/scoring.h"

#include <gtest/gtest.h>

#include <cstdio>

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

}  // namespace
}  // namespace rio10
