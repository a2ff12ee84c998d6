// summary.json of a test-split job as the leaderboard publishes it (EvaluateOptions::release)
// against the trial's reconstruction attack: confidences 1..N and a known outcome per frame.
#include "eval/scoring/evaluation_summary.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tests/testing/json_schema_check.h"
#include "tests/testing/outcome_attack.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using nlohmann::json;

// How much better than the overall majority the attacker may guess: about the spread of one
// group's rate of correct frames at the minimum group size, 1 / (2 sqrt(100)).
constexpr double kChanceMargin = 0.05;

// 320 test frames: seq01_03 (160), seq01_04 (40), seq02_03 (120), in benchmark order. Every
// frame predicted, with confidence 1..N as in the trial; correct frames (dt 1 cm) follow a
// fixed pseudo-random pattern of about one half, the others are 1 m off.
struct Trial {
  std::vector<PoseRecord> truth;
  std::vector<FrameScore> scores;
  std::vector<bool> correct;
  std::vector<testing::AttackedFrame> attacked;
  PoseFile predictions;
};

Trial MakeTrial() {
  Trial trial;
  const std::vector<std::pair<SequenceId, int>> sequences = {
      {{1, 3}, 160}, {{1, 4}, 40}, {{2, 3}, 120}};
  std::uint32_t state = 12345;
  for (const auto& [sequence, count] : sequences) {
    for (int i = 0; i < count; ++i) {
      PoseRecord record;
      record.frame = FrameId{sequence, i};
      trial.truth.push_back(record);
      state = state * 1664525u + 1013904223u;
      const bool correct = (state >> 16) % 2 == 0;
      FrameScore score;
      score.predicted = true;
      score.dt_m = correct ? 0.01 : 1.0;
      score.dr_deg = 1.0;
      score.dcre = correct ? 0.01 : 0.4;
      score.confidence = static_cast<double>(trial.scores.size() + 1);
      trial.scores.push_back(score);
      trial.correct.push_back(correct);
      char scene[8];
      std::snprintf(scene, sizeof(scene), "seq%02d", sequence.scene);
      trial.attacked.push_back({scene, sequence.ToString(), *score.confidence});
    }
  }
  trial.predictions.name = "PRED.txt";
  trial.predictions.has_confidence = true;
  return trial;
}

EvaluationSummary Summarize(const Trial& trial, std::optional<PublicRelease> release,
                            const StatsTable* stats = nullptr) {
  EvaluateOptions options;
  options.split = Split::kTest;
  options.release = release;
  options.stats_file = "stats.txt";
  return SummarizeEvaluation(trial.truth, trial.scores, UnscoredPredictions{}, trial.predictions,
                             options, stats);
}

std::string SchemaProblems(const json& summary) {
  testing::JsonSchemaChecker checker;
  return testing::JsonSchemaChecker::Join(
      checker.Check(summary, testing::SourceDir() / "schemas" / "summary.schema.json"));
}

TEST(TrialAttack, TheFullCurveGivesAwayEveryFrame) {
  const Trial trial = MakeTrial();
  const json summary = Summarize(trial, std::nullopt).json;
  EXPECT_EQ(SchemaProblems(summary), "");
  EXPECT_TRUE(summary["release"].is_null());
  const testing::AttackOutcome outcome =
      testing::ReconstructOutcomes(summary, trial.attacked, trial.correct);
  EXPECT_EQ(outcome.accuracy, 1.0);
  EXPECT_EQ(outcome.smallest_group, 1u);
  EXPECT_LT(outcome.baseline, 0.6);
}

TEST(TrialAttack, APublicReleaseLeavesOnlyTheOverallRate) {
  const Trial trial = MakeTrial();
  const EvaluationSummary released = Summarize(trial, PublicRelease{});
  const json& summary = released.json;
  EXPECT_EQ(SchemaProblems(summary), "");
  EXPECT_EQ(summary["release"]["min_frames"], 100);
  const testing::AttackOutcome outcome =
      testing::ReconstructOutcomes(summary, trial.attacked, trial.correct);
  EXPECT_GE(outcome.smallest_group, kPublicReleaseMinFrames);
  EXPECT_LE(outcome.accuracy, outcome.baseline + kChanceMargin) << "baseline " << outcome.baseline;

  // Curve: steps of >= 100 frames (100, 100, then the last 120 with the short rest).
  const json& confidence = summary["confidence"];
  EXPECT_EQ(confidence["min_frames_per_step"], 100);
  ASSERT_EQ(confidence["recall"].size(), 4u);
  for (std::size_t k = 1; k < confidence["recall"].size(); ++k) {
    const double step =
        (confidence["recall"][k].get<double>() - confidence["recall"][k - 1].get<double>()) *
        static_cast<double>(trial.truth.size());
    EXPECT_GE(step, 100 - 1e-9) << "step " << k;
  }
  // seq01_04 (40 frames) is withheld, and with it seq01_03: seq01 minus seq01_03 would be it.
  // Scenes of 200 and 120 frames are published.
  EXPECT_EQ(summary["per_scene"][0]["frames"], 200);
  EXPECT_TRUE(summary["per_scene"][0]["metrics"].is_object());
  EXPECT_TRUE(summary["per_scene"][1]["metrics"].is_object());
  const json& sequences = summary["per_sequence"];
  ASSERT_EQ(sequences.size(), 3u);
  EXPECT_TRUE(sequences[0]["metrics"].is_null());
  EXPECT_EQ(sequences[0]["withheld"], "protects a group of fewer than 100 frames");
  EXPECT_TRUE(sequences[1]["metrics"].is_null());
  EXPECT_EQ(sequences[1]["withheld"], "fewer than 100 frames");
  EXPECT_EQ(sequences[1]["frames"], 40);
  EXPECT_TRUE(sequences[2]["metrics"].is_object());
  // summary.txt says so instead of printing the rows.
  EXPECT_NE(released.text.find("seq01_04      40      withheld (fewer than 100 frames)"),
            std::string::npos)
      << released.text;
  EXPECT_NE(released.text.find("points in buckets of at least 100 frames"), std::string::npos);
}

TEST(TrialAttack, AFewPredictedFramesShowNoMediansCurvesOrConfidence) {
  Trial trial = MakeTrial();
  for (std::size_t i = 10; i < trial.scores.size(); ++i) trial.scores[i] = FrameScore{};
  const EvaluationSummary released = Summarize(trial, PublicRelease{});
  const json& summary = released.json;
  EXPECT_EQ(SchemaProblems(summary), "");
  EXPECT_TRUE(summary["metrics"]["median_dt_m"].is_null());
  EXPECT_EQ(summary["metrics"]["withheld"]["median_dt_m"], "fewer than 100 predicted frames");
  EXPECT_TRUE(summary["curves"]["dcre"].is_null());
  EXPECT_EQ(summary["curves"]["withheld"], "fewer than 100 predicted frames");
  EXPECT_TRUE(summary["confidence"]["recall"].is_null());
  EXPECT_EQ(summary["confidence"]["withheld"], "fewer than 100 frames with a confidence");
  // The overall fractions are still the score.
  EXPECT_TRUE(summary["metrics"]["e_a_0.05m_5deg"].is_number());
  // Offline, the same scores give every value.
  const json full = Summarize(trial, std::nullopt).json;
  EXPECT_TRUE(full["metrics"]["median_dt_m"].is_number());
  EXPECT_FALSE(full["metrics"].contains("withheld"));
  EXPECT_TRUE(full["curves"]["dcre"].is_object());
  EXPECT_EQ(full["confidence"]["recall"].size(), 11u);
}

// Stats rows: 30 texture-less frames (VoL 20) among well-textured ones (VoL 40), every frame of
// medium context and not novel; NCCOEFF 0.5 for those 30 frames, 0.9 for the others.
StatsTable TrialStats(const Trial& trial) {
  std::string text =
      "frame\tNSSD\tNCCOEFF\tSemanticChange\tGeometricChange\tVoL\tContext\tPoseNovelity\n";
  for (std::size_t i = 0; i < trial.truth.size(); ++i) {
    const bool odd = i < 30;
    text += trial.truth[i].frame.ToString() + (odd ? "\t0.1\t0.5\t0.0\t5.0\t20.0\t1.0\t100.0\n"
                                                   : "\t0.1\t0.9\t0.0\t5.0\t40.0\t1.0\t100.0\n");
  }
  return ParseStatsTable(text, "stats.txt").value();
}

TEST(TrialAttack, SmallFilterSubsetsAndCorrelationBinsAreWithheld) {
  const Trial trial = MakeTrial();
  const StatsTable stats = TrialStats(trial);
  const json summary = Summarize(trial, PublicRelease{}, &stats).json;
  EXPECT_EQ(SchemaProblems(summary), "");
  std::map<std::string, json> filters;
  for (const json& f : summary["filters"]) filters[f["name"]] = f;
  EXPECT_EQ(filters["texture-less"]["frames"], 30);
  EXPECT_TRUE(filters["texture-less"]["e_f_0.15"].is_null());
  EXPECT_EQ(filters["texture-less"]["withheld"], "fewer than 100 frames");
  // Well-textured would be the frames with stats minus texture-less ones.
  EXPECT_TRUE(filters["well-textured"]["e_f_0.15"].is_null());
  EXPECT_EQ(filters["well-textured"]["withheld"], "protects a group of fewer than 100 frames");
  EXPECT_TRUE(filters["medium context"]["e_f_0.15"].is_number());
  EXPECT_TRUE(filters["not novel poses"]["e_f_0.15"].is_number());
  EXPECT_FALSE(filters["high context"].contains("withheld"));  // empty: nothing to hide

  const json* nccoeff = nullptr;
  for (const json& c : summary["change_correlation"]) {
    if (c["statistic"] == "NCCOEFF") nccoeff = &c;
  }
  ASSERT_NE(nccoeff, nullptr);
  const json& bins = (*nccoeff)["bins"];
  const json& running = (*nccoeff)["running_average"];
  std::size_t withheld = 0;
  for (std::size_t k = 0; k < bins.size(); ++k) {
    if (bins[k].contains("withheld")) {
      ++withheld;
      EXPECT_TRUE(bins[k]["e_f_0.15"].is_null());
      EXPECT_GT(bins[k]["frames"].get<int>(), 0);
    }
  }
  EXPECT_EQ(withheld, 2u);  // the 30 frames' bin and the 290 frames' bin that would give it
  // Bin 45 (0.5) and bin 81 (0.9): the averages of windows over them are null, the others not.
  EXPECT_TRUE(running[45].is_null());
  EXPECT_TRUE(running[81].is_null());
  EXPECT_TRUE(running[20].is_number());
  EXPECT_TRUE(running[63].is_number());
  // Offline everything is there.
  const json full = Summarize(trial, std::nullopt, &stats).json;
  for (const json& f : full["filters"]) EXPECT_FALSE(f.contains("withheld")) << f.dump();
}

TEST(TrialAttack, IgnoredFrameExamplesAreNotReleased) {
  const Trial trial = MakeTrial();
  EvaluateOptions options;
  options.split = Split::kTest;
  options.release = PublicRelease{};
  UnscoredPredictions unscored;
  unscored.ignored = 1;
  unscored.ignored_examples = {"seq01_03/frame-000999"};
  const json released =
      SummarizeEvaluation(trial.truth, trial.scores, unscored, trial.predictions, options, nullptr)
          .json;
  EXPECT_EQ(released["frames"]["ignored_unknown"], 1);
  EXPECT_TRUE(released["frames"]["ignored_examples"].empty());
}

// Millimetre-level medians: with 2 fixed decimals every such method read "(0.00, 0.11)".
TEST(SummaryText, MediansHaveFourSignificantDigits) {
  Trial trial = MakeTrial();
  for (FrameScore& score : trial.scores) {
    score.dt_m = 0.0031;
    score.dr_deg = 0.1134;
  }
  const EvaluationSummary summary = Summarize(trial, std::nullopt);
  EXPECT_NE(summary.text.find("(0.003100, 0.1134)"), std::string::npos) << summary.text;
  EXPECT_DOUBLE_EQ(summary.json["metrics"]["median_dt_m"].get<double>(), 0.0031);
  // Large errors keep 4 significant digits too, without an exponent.
  for (FrameScore& score : trial.scores) score.dr_deg = 122.41;
  EXPECT_NE(Summarize(trial, std::nullopt).text.find("(0.003100, 122.4)"), std::string::npos);
}

}  // namespace
}  // namespace rio10
