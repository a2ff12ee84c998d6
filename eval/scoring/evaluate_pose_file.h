// `rio10 eval` as one library call (docs/METRICS.md): reads a prediction file, prints its
// problems, scores it against the split (eval/scoring/evaluate.h) and writes DIR/errors.txt,
// summary.json, summary.txt, report.html.
#pragma once

#include <filesystem>
#include <string>

#include "eval/dataset/dataset.h"
#include "eval/formats/pose_file.h"
#include "eval/scoring/evaluate.h"
#include "metrics/base/expected.h"

namespace rio10 {

// Reads a prediction file as `rio10 eval` does: refuses far more lines than the split has
// frames (parse_options.split_frames, else the frames the dataset lists for val and test),
// prints the file's problems to stderr (each naming its line) and fails when it is unusable.
Expected<PoseFile> ReadPredictionFile(const Dataset& dataset,
                                      const std::filesystem::path& predictions,
                                      const PoseFileOptions& parse_options, Split split);

// Prints to stderr, each line starting with `verb: warning:`, a warning when ground-truth
// frames have no stats.txt row (they are left out of the challenge filters) and the convention
// hints of a scored file (EvaluationResult::warnings).
void PrintEvaluationWarnings(const EvaluationResult& result, const PoseFile& file,
                             const EvaluateOptions& options, const std::string& verb);

// `rio10 eval`: ReadPredictionFile, Evaluate, PrintEvaluationWarnings ("rio10 eval"), then
// WriteEvaluationOutputs into out_dir.
Expected<EvaluationResult> EvaluatePoseFileToFolder(const Dataset& dataset,
                                                    const std::filesystem::path& predictions,
                                                    const PoseFileOptions& parse_options,
                                                    const EvaluateOptions& options,
                                                    const std::filesystem::path& out_dir);

}  // namespace rio10
