// `rio10 eval --sequence-lengths`: the summary of the refined poses of each sequence length
// (docs/METRICS.md#sequences, thesis Fig. 8.7), tracking = the ground truth; summary.json's
// `sequences` (schemas/summary.schema.json) and a table in summary.txt.
#pragma once

#include <cstddef>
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

// The predictions refined over sequences of each length (sorted, each once; docs/METRICS.md
// "Sequences"), tracking = `truth`, the split's ground truth. Evaluate scores them in the same
// pass over the depth maps as the predictions themselves.
struct RefinedSequenceFile {
  int length = 0;
  PoseFile file;
  std::size_t blended = 0;  // frames whose pose is the blend of their window's largest cluster
  std::size_t filled = 0;   // of those, frames without a prediction of their own
};
Expected<std::vector<RefinedSequenceFile>> RefineSequenceLengths(
    const PoseFile& predictions, const std::vector<PoseRecord>& truth,
    const std::vector<int>& lengths);

// summary.json's `sequences` from the results of the refined files (parallel to `refined`):
// one entry per length and length 1, the plain predictions (`plain`, the main result), unless 1
// was asked for, then it is refined like the others (and equals them).
SequenceScores SummarizeSequenceLengths(const EvaluationResult& plain,
                                        const std::vector<RefinedSequenceFile>& refined,
                                        const std::vector<EvaluationResult>& results);

// The lengths used by the leaderboard (thesis Fig. 8.7: short, medium, long).
std::vector<int> DefaultSequenceLengths();

}  // namespace rio10
