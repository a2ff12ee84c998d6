// `rio10 eval` as one library call (docs/METRICS.md): reads a prediction file, prints its
// problems, scores it against the split (eval/scoring/evaluate.h) and writes DIR/errors.txt,
// summary.json, summary.txt, report.html.
#pragma once

#include <filesystem>

#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "eval/scoring/evaluate.h"
#include "metrics/base/expected.h"

namespace rio10 {

// Prints the pose file's problems to stderr, a warning when ground-truth frames have no
// stats.txt row (they are left out of the challenge filters), and the convention hints
// (EvaluationResult::warnings). Fails when the file is unusable,
// or has far more lines than the split has frames (parse_options.split_frames, else the
// frames the dataset lists for the split).
Expected<EvaluationResult> EvaluatePoseFileToFolder(const Dataset& dataset,
                                                    const std::filesystem::path& predictions,
                                                    const PoseFileOptions& parse_options,
                                                    const EvaluateOptions& options,
                                                    const std::filesystem::path& out_dir);

}  // namespace rio10
