// `rio10 eval`: scores a prediction file against a split (eval/scoring/evaluate.h; the metrics
// are in docs/METRICS.md).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/scoring/evaluate_pose_file.h"

namespace rio10 {
namespace {

constexpr int kMaxSequenceLength = 1000000;

// "10,30,100" -> {10, 30, 100}; nullopt unless every item is an integer 1..kMaxSequenceLength.
std::optional<std::vector<int>> ParseSequenceLengths(const std::string& text) {
  std::vector<int> lengths;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    int value = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() || value < 1 ||
        value > kMaxSequenceLength) {
      return std::nullopt;
    }
    lengths.push_back(value);
    start = comma + 1;
  }
  return lengths;
}

struct EvalArguments {
  std::string root, split_name, prediction, out, convention_name, sequence_lengths;
  std::string ground_truth, intrinsics, stats, depth_store, annotations;
  bool json = false;
};

void AddEvalOptions(CLI::App& app, EvalArguments& args, EvaluateOptions& options) {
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
  app.add_option("--annotations", args.annotations,
                 "3RScan.json with the rigid motions of the moved objects, for the object-aligned "
                 "failures (thesis Tbl. 8.2); default: ROOT/3RScan.json (without it the figure "
                 "is reported as not available)")
      ->check(CLI::ExistingFile);
  cli::AddConvention(app, args.convention_name);
  app.add_flag("--behind-camera-fails", options.behind_camera_counts_as_failure,
               "count points behind the predicted camera (X'z <= 0) as DCRE 1 (default: the "
               "official arithmetic)");
  app.add_option("--sequence-lengths", args.sequence_lengths,
                 "also score the poses refined over sequences of these lengths, e.g. 10,30,100 "
                 "(thesis Fig. 8.7; tracking = the ground truth; docs/METRICS.md#sequences)")
      ->check(CLI::Validator(
          [](const std::string& text) {
            return ParseSequenceLengths(text)
                       ? std::string()
                       : "'" + text + "' is not a list of lengths 1 to " +
                             std::to_string(kMaxSequenceLength) + " separated by commas";
          },
          "S,S,..."));
  cli::AddJobs(app, options.threads);
  cli::AddQuiet(app, options.quiet);
  cli::AddJson(app, args.json, "DIR/summary.json (schemas/summary.schema.json)");
  app.add_option("--out", args.out, "output folder DIR (created)")->required();
  cli::AddPoseFile(app, args.prediction, "the prediction pose file (.gz accepted)")
      ->check(CLI::ExistingFile);
}

}  // namespace

int RunEval(int argc, char** argv) {
  CLI::App app{
      "Score camera re-localization predictions against a RIO10 split (docs/METRICS.md): "
      "per-frame dt, dr and DCRE (DIR/errors.txt), the summary table of thesis Tbl. 8.1 "
      "(DIR/summary.txt, DIR/summary.json), and DIR/report.html with the cumulative curves, "
      "per-filter bars and change-correlation curves. Exit code 0: written, 1: an input is "
      "unusable (a data error names the file), 2: bad arguments (also a file that does not "
      "exist).",
      "rio10 eval"};
  EvalArguments args;
  EvaluateOptions options;
  AddEvalOptions(app, args, options);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  PoseFileOptions parse_options;
  parse_options.convention = *ParsePoseConvention(args.convention_name);
  options.split = *ParseSplit(args.split_name);
  if (!args.ground_truth.empty()) options.ground_truth_file = args.ground_truth;
  if (!args.intrinsics.empty()) options.intrinsics_file = args.intrinsics;
  if (!args.stats.empty()) options.stats_file = args.stats;
  if (!args.depth_store.empty()) options.depth_store = args.depth_store;
  if (!args.sequence_lengths.empty()) {
    options.sequence_lengths = *ParseSequenceLengths(args.sequence_lengths);
  }
  if (!args.annotations.empty()) options.annotations_file = args.annotations;
  auto dataset = Dataset::Open(args.root);
  auto result = dataset ? EvaluatePoseFileToFolder(*dataset, args.prediction, parse_options,
                                                   options, args.out)
                        : Expected<EvaluationResult>(dataset.error());
  if (!result) {
    std::fprintf(stderr, "rio10 eval: %s\n", result.message().c_str());
    return cli::kExitFailed;
  }
  if (args.json) return cli::PrintResultFile("eval", args.out + "/summary.json");
  if (!options.quiet) {
    std::fputs(result->summary_text.c_str(), stdout);
    std::printf("\nwrote %s/{errors.txt,summary.json,summary.txt,report.html}\n", args.out.c_str());
  }
  return cli::kExitOk;
}

}  // namespace rio10
