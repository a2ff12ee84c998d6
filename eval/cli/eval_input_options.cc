#include "eval/cli/eval_input_options.h"

#include "eval/cli_grammar/cli_grammar.h"

namespace rio10 {

void AddEvalInputOptions(CLI::App& app, EvalInputArguments& args, EvaluateOptions& options) {
  app.add_option("--data", args.root, "dataset ROOT (seqXX/seqXX_YY/frame-NNNNNN.*)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cli::AddSplit(app, args.split_name, {"val", "test"}, "split to evaluate");
  app.add_option("--ground-truth", args.ground_truth,
                 "ground-truth pose file (e.g. the official GT_RIO10.txt); default: the "
                 "per-frame pose.txt files of ROOT")
      ->check(CLI::ExistingFile);
  app.add_option("--intrinsics", args.intrinsics,
                 "intrinsics table `seqXX_YY fx fy cx cy` for 540 px wide images; default: "
                 "ROOT/intrinsics.txt or the official ones")
      ->check(CLI::ExistingFile);
  app.add_option("--stats", args.stats,
                 "stats.txt (docs/METRICS.md): adds challenge filters and change correlation")
      ->check(CLI::ExistingFile);
  app.add_option("--depth-store", args.depth_store,
                 "depth store from `rio10 pack-depth` instead of the depth PNGs")
      ->check(CLI::ExistingFile);
  cli::AddConvention(app, args.convention_name);
  app.add_flag("--behind-camera-fails", options.behind_camera_counts_as_failure,
               "count points behind the predicted camera (X'z <= 0) as DCRE 1 (default: the "
               "official arithmetic)");
  cli::AddJobs(app, options.threads);
  cli::AddQuiet(app, options.quiet);
}

void ApplyEvalInputArguments(const EvalInputArguments& args, PoseFileOptions& parse_options,
                             EvaluateOptions& options) {
  parse_options.convention = *ParsePoseConvention(args.convention_name);
  options.split = *ParseSplit(args.split_name);
  if (!args.ground_truth.empty()) options.ground_truth_file = args.ground_truth;
  if (!args.intrinsics.empty()) options.intrinsics_file = args.intrinsics;
  if (!args.stats.empty()) options.stats_file = args.stats;
  if (!args.depth_store.empty()) options.depth_store = args.depth_store;
}

}  // namespace rio10
