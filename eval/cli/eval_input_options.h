// The options of `rio10 eval` that say what is scored against what, shared with `rio10 compare`
// (declared once, so both verbs spell, check and document them alike): --data, --split,
// --ground-truth, --intrinsics, --stats, --depth-store, --annotations, --sequence-lengths,
// --convention, --behind-camera-fails, --jobs, --quiet.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "eval/formats/pose_file.h"
#include "eval/scoring/evaluate.h"

namespace rio10 {

struct EvalInputArguments {
  std::string root, split_name, convention_name;
  std::string ground_truth, intrinsics, stats, depth_store, annotations, sequence_lengths;
};

// Declares the options on `app`; flags (--behind-camera-fails, --jobs, --quiet) go straight into
// `options`, the rest into `args` until ApplyEvalInputArguments.
void AddEvalInputOptions(CLI::App& app, EvalInputArguments& args, EvaluateOptions& options);

// After a successful parse: the split, files and convention into the options.
void ApplyEvalInputArguments(const EvalInputArguments& args, PoseFileOptions& parse_options,
                             EvaluateOptions& options);

}  // namespace rio10
