// `rio10 filters`: the challenge filters of docs/METRICS.md over a stats.txt, with their scores
// when an errors file is given (thesis Tbl. 8.3 / 8.4).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/scoring/filter_scores.h"

namespace rio10 {
namespace {

struct FiltersArguments {
  std::string stats_path, errors_path, split_name;
  bool as_json = false, quiet = false;
};

void AddFiltersOptions(CLI::App& app, FiltersArguments& args) {
  app.add_option("--stats", args.stats_path, "stats.txt (docs/METRICS.md)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--errors", args.errors_path,
                 "errors.txt of `rio10 eval` or the official evaluator")
      ->check(CLI::ExistingFile);
  app.add_option("--split", args.split_name,
                 "only frames of this split of the official benchmark (val or test); default: "
                 "with --errors the split of its frames (when they are of one split), else "
                 "every row of stats.txt")
      ->check(CLI::IsMember({"val", "test"}));
  cli::AddJson(app, args.as_json, "the filters (an array)");
  cli::AddQuiet(app, args.quiet);
}

}  // namespace

int RunFilters(int argc, char** argv) {
  CLI::App app{
      "List the nine challenge filters of docs/METRICS.md (thesis Tbl. 8.3) with the number of "
      "frames of stats.txt in each; with --errors also each filter's e_f(0.15), the fraction "
      "of its frames with DCRE < 0.15 (frames without an errors line, or with the official "
      "DCRE -1 of an unmeasured frame, count as failures). Exit "
      "code 0: printed, 1: a file is unusable (the message names file and line), 2: bad "
      "arguments (also a file that does not exist).",
      "rio10 filters"};
  FiltersArguments args;
  AddFiltersOptions(app, args);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  std::optional<Split> split;
  if (!args.split_name.empty()) split = ParseSplit(args.split_name);
  const Expected<FilterScoring> scoring =
      ScoreFiltersOfFiles(args.stats_path, args.errors_path, split);
  if (!scoring) {
    std::fprintf(stderr, "rio10 filters: %s\n", scoring.message().c_str());
    return cli::kExitFailed;
  }
  if (scoring->inferred_split && !args.quiet) {
    std::fprintf(stderr,
                 "rio10 filters: scoring the rows of the %s split (the split of %s's frames; "
                 "--split to choose)\n",
                 std::string(SplitName(*scoring->inferred_split)).c_str(),
                 args.errors_path.c_str());
  }
  if (scoring->unmeasured_frames > 0 && !args.quiet) {
    std::fprintf(stderr,
                 "rio10 filters: %zu frames of %s have DCRE -1 (the official evaluator's mark for "
                 "a frame without a depth map): counted as failures\n",
                 scoring->unmeasured_frames, args.errors_path.c_str());
  }
  if (args.as_json) {
    std::printf("%s\n", FilterScoresJson(*scoring).dump(1).c_str());
  } else if (!args.quiet) {
    std::fputs(FormatFilterTable(*scoring).c_str(), stdout);
  }
  return cli::kExitOk;
}

}  // namespace rio10
