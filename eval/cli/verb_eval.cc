// `rio10 eval`: scores a prediction file against a split (eval/scoring/evaluate.h, SPEC sections
// 4-5).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "eval/cli/verbs.h"
#include "eval/formats/pose_file_problems.h"
#include "eval/scoring/evaluate.h"

namespace rio10 {

int RunEval(int argc, char** argv) {
  CLI::App app{
      "Score camera re-localization predictions against a RIO10 split (SPEC sections 4 and 5): "
      "per-frame dt, dr and DCRE (DIR/errors.txt), the summary table of thesis Tbl. 8.1 "
      "(DIR/summary.txt, DIR/summary.json), and DIR/report.html with the cumulative curves, "
      "per-filter bars and change-correlation curves. Exit code 0: written, 1: an input is "
      "unusable (a data error names the file), 2: bad arguments (also a file that does not "
      "exist).",
      "rio10 eval"};
  std::string root, split_name = "val", prediction, out, convention_name = "camera-to-world";
  std::string ground_truth, intrinsics, stats, depth_store;
  EvaluateOptions options;
  app.add_option("--data", root, "dataset ROOT (seqXX/seqXX_YY/frame-NNNNNN.*)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--split", split_name, "split to evaluate: val or test")->capture_default_str();
  app.add_option("--ground-truth", ground_truth,
                 "ground-truth pose file (e.g. the official GT_RIO10.txt); default: the "
                 "per-frame pose.txt files of ROOT")
      ->check(CLI::ExistingFile);
  app.add_option("--intrinsics", intrinsics,
                 "intrinsics table `seqXX_YY fx fy cx cy` for 540 px wide images; default: "
                 "ROOT/intrinsics.txt or the official ones")
      ->check(CLI::ExistingFile);
  app.add_option("--stats", stats,
                 "stats.txt (SPEC 5): adds challenge filters and change correlation")
      ->check(CLI::ExistingFile);
  app.add_option("--depth-store", depth_store,
                 "depth store from `rio10 pack-depth` instead of the depth PNGs")
      ->check(CLI::ExistingFile);
  app.add_option("--convention", convention_name,
                 "pose convention of PRED: camera-to-world, world-to-camera or kapture")
      ->capture_default_str();
  app.add_flag("--behind-camera-fails", options.behind_camera_counts_as_failure,
               "count points behind the predicted camera (X'z <= 0) as DCRE 1 (default: the "
               "official arithmetic)");
  app.add_option("--jobs", options.threads, "threads (0 = all cores)")->capture_default_str();
  app.add_flag("--quiet", options.quiet, "no progress line and no table on stdout");
  app.add_option("--out", out, "output folder DIR (created)")->required();
  app.add_option("predictions", prediction, "prediction file PRED.txt (gzip accepted)")
      ->required()
      ->check(CLI::ExistingFile);
  options.quiet = false;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const auto split = ParseSplit(split_name);
  if (!split || *split == Split::kTrain) {
    std::fprintf(stderr, "rio10 eval: --split must be val or test, not '%s'\n", split_name.c_str());
    return 2;
  }
  const auto convention = ParsePoseConvention(convention_name);
  if (!convention) {
    std::fprintf(stderr, "rio10 eval: unknown --convention '%s'\n", convention_name.c_str());
    return 2;
  }
  options.split = *split;
  if (!ground_truth.empty()) options.ground_truth_file = ground_truth;
  if (!intrinsics.empty()) options.intrinsics_file = intrinsics;
  if (!stats.empty()) options.stats_file = stats;
  if (!depth_store.empty()) options.depth_store = depth_store;

  auto dataset = Dataset::Open(root);
  if (!dataset) {
    std::fprintf(stderr, "rio10 eval: %s\n", dataset.message().c_str());
    return 1;
  }
  PoseFileOptions parse_options;
  parse_options.convention = *convention;
  auto predictions = ReadPoseFile(prediction, parse_options);
  if (!predictions) {
    std::fprintf(stderr, "rio10 eval: %s\n", predictions.message().c_str());
    return 1;
  }
  std::fputs(FormatPoseFileProblems(*predictions).c_str(), stderr);
  if (!predictions->usable()) {
    std::fprintf(stderr, "rio10 eval: %s is unusable (%zu errors, %zu usable lines)\n",
                 prediction.c_str(), predictions->error_count(), predictions->records.size());
    return 1;
  }
  const bool quiet = options.quiet;
  auto result = Evaluate(*dataset, *predictions, options);
  if (!result) {
    std::fprintf(stderr, "rio10 eval: %s\n", result.message().c_str());
    return 1;
  }
  // Frames without a stats.txt row are left out of the challenge filters: say so (a stats.txt
  // of the other split gives empty filters otherwise without a word).
  if (const auto& s = result->summary; s.contains("stats") && s["stats"].is_object()) {
    const auto without = s["stats"].value("frames_without_stats", std::size_t{0});
    if (without > 0) {
      std::fprintf(stderr,
                   "rio10 eval: warning: %s: %zu of %zu ground-truth frames have no row; the "
                   "challenge filters and change correlation count only the %zu with one\n",
                   stats.c_str(), without, s["frames"].value("ground_truth", std::size_t{0}),
                   s["stats"].value("frames_with_stats", std::size_t{0}));
    }
  }
  if (Status s = WriteEvaluationOutputs(*result, out); !s) {
    std::fprintf(stderr, "rio10 eval: %s\n", s.message().c_str());
    return 1;
  }
  if (!quiet) {
    std::fputs(result->summary_text.c_str(), stdout);
    std::printf("\nwrote %s/{errors.txt,summary.json,summary.txt,report.html}\n", out.c_str());
  }
  return 0;
}

}  // namespace rio10
