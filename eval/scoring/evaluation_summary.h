// The content of summary.json and summary.txt of `rio10 eval` (eval/scoring/evaluate.h) from the
// scores of the ground-truth frames: the overall table, per scene and sequence, the cumulative
// curves, precision/recall by confidence and, with stats, the challenge filters and the change
// correlation.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/formats/pose_file.h"
#include "eval/formats/stats_table.h"
#include "eval/scoring/evaluate.h"
#include "metrics/recall_summary.h"

namespace rio10 {

// Prediction records that were not scored.
struct UnscoredPredictions {
  std::size_t ignored = 0;                    // frames outside the split
  std::size_t non_finite = 0;                 // frames of the split with a non-finite pose
  std::vector<std::string> ignored_examples;  // the first few frames outside the split
};

struct EvaluationSummary {
  nlohmann::json json;  // schemas/summary.schema.json
  std::string text;
};

// `scores` is parallel to `truth`; `stats` is null without --stats.
EvaluationSummary SummarizeEvaluation(const std::vector<PoseRecord>& truth,
                                      const std::vector<FrameScore>& scores,
                                      const UnscoredPredictions& unscored,
                                      const PoseFile& predictions, const EvaluateOptions& options,
                                      const StatsTable* stats);

}  // namespace rio10
