// `rio10 eval --sequence-lengths`: the summary of the refined poses of each sequence length
// (docs/METRICS.md#sequences, thesis Fig. 8.7), tracking = the ground truth; summary.json's
// `sequences` (schemas/summary.schema.json) and a table in summary.txt.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "eval/scoring/evaluate.h"
#include "metrics/base/expected.h"

namespace rio10 {

struct SequenceScores {
  nlohmann::json json;  // summary.json's `sequences`
  std::string text;     // the block appended to summary.txt
};

// One entry per length of options.sequence_lengths (sorted, each once) and length 1: the
// plain predictions (`plain`, the main result), unless 1 is asked for, then it is
// refined like the others (and equals them). Each refined length is scored by Evaluate with
// the same options (ground truth, stats, release, depth source), which reads the depth maps
// again. `truth` is the split's ground truth (the tracking).
Expected<SequenceScores> ScoreSequenceLengths(const Dataset& dataset, const PoseFile& predictions,
                                              const std::vector<PoseRecord>& truth,
                                              const EvaluationResult& plain,
                                              const EvaluateOptions& options);

// The lengths used by the leaderboard (thesis Fig. 8.7: short, medium, long).
std::vector<int> DefaultSequenceLengths();

}  // namespace rio10
