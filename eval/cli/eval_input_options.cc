#include "eval/cli/eval_input_options.h"

#include <algorithm>
#include <charconv>
#include <optional>
#include <vector>

#include "eval/cli_grammar/cli_grammar.h"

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

}  // namespace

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
  app.add_option("--annotations", args.annotations,
                 "3RScan.json with the rigid motions of the moved objects, for the object-aligned "
                 "failures (thesis Tbl. 8.2); default: ROOT/3RScan.json (without it the figure "
                 "is reported as not available)")
      ->check(CLI::ExistingFile);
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
  if (!args.annotations.empty()) options.annotations_file = args.annotations;
  if (!args.sequence_lengths.empty()) {
    options.sequence_lengths = *ParseSequenceLengths(args.sequence_lengths);
  }
}

}  // namespace rio10
