// `rio10 validate`: checks a pose file against the frames of a split (docs/FORMATS.md#pose-files)
// and prints the report (submissions/validation.h) as text or JSON.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "eval/cli_grammar/cli_grammar.h"
#include "submissions/validate_inputs.h"
#include "submissions/verbs.h"

namespace rio10 {
namespace {

struct ValidateArguments {
  std::string split_name, ground_truth_path, data_root, prediction_path, convention_name;
  bool json = false, quiet = false;
  std::size_t max_problems = 100;
};

void AddValidateOptions(CLI::App& app, ValidateArguments& args) {
  cli::AddSplit(app, args.split_name, {"val", "test"}, "the evaluated split");
  auto* gt_option = app.add_option(
      "--ground-truth", args.ground_truth_path,
      "a ground-truth pose file (camera-to-world, like the official GT_RIO10.txt; .gz accepted): "
      "its frames of the split's sequences are the expected frames, and its poses enable the "
      "inverted-poses and quaternion-order hints");
  auto* data_option = app.add_option(
      "--data", args.data_root,
      "a RIO10 dataset ROOT (docs/FORMATS.md#dataset-layout): the expected frames are the frames "
      "found in the "
      "split's sequence folders; the convention hints use a sample of their pose.txt files "
      "when present (val)");
  gt_option->excludes(data_option);
  cli::AddConvention(app, args.convention_name);
  cli::AddJson(app, args.json, "the report (schemas/validation_report.schema.json)");
  cli::AddQuiet(app, args.quiet);
  app.add_option("--max-problems", args.max_problems,
                 "problems listed at most (the rest are counted)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  cli::AddPoseFile(app, args.prediction_path, "the pose file to check (.gz accepted)");
}

bool FileExists(const std::string& path, const char* what) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return true;
  std::fprintf(stderr, "rio10 validate: %s '%s': file not found\n", what, path.c_str());
  return false;
}

}  // namespace

int RunValidate(int argc, char** argv) {
  CLI::App app{
      "Check a pose file (frame_id qw qx qy qz tx ty tz [confidence], camera-to-world; the "
      "rules are in docs/FORMATS.md#pose-files) against the frames of a split: every problem with "
      "its line "
      "number and a hint, frames outside the split (ignored), frames of the split without a "
      "pose (not predicted: they count as failures), per-sequence coverage, and a hint when the "
      "poses look inverted. Exit code 0: usable (warnings allowed), 1: not usable, 2: bad "
      "arguments.",
      "rio10 validate"};
  ValidateArguments args;
  AddValidateOptions(app, args);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  if (args.ground_truth_path.empty() == args.data_root.empty()) {
    std::fprintf(stderr,
                 "rio10 validate: give exactly one of --ground-truth FILE or --data ROOT\n");
    return cli::kExitUsage;
  }
  if (!FileExists(args.prediction_path, "PRED")) return cli::kExitUsage;
  if (!args.ground_truth_path.empty() && !FileExists(args.ground_truth_path, "--ground-truth")) {
    return cli::kExitUsage;
  }
  std::optional<Dataset> dataset;
  if (!args.data_root.empty()) {
    auto opened = Dataset::Open(args.data_root);
    if (!opened) {
      std::fprintf(stderr, "rio10 validate: %s\n", opened.message().c_str());
      return cli::DatasetOpenExitCode(args.data_root);
    }
    dataset = std::move(*opened);
  }
  ValidationRequest request{*ParseSplit(args.split_name),
                            args.ground_truth_path,
                            dataset ? &*dataset : nullptr,
                            args.prediction_path,
                            {}};
  request.parse_options.convention = *ParsePoseConvention(args.convention_name);
  request.parse_options.max_problems = args.max_problems;
  const Expected<ValidationReport> report = ValidatePredictionFile(request);
  if (!report) {
    std::fprintf(stderr, "rio10 validate: %s\n", report.message().c_str());
    return cli::kExitFailed;
  }
  if (args.json) {
    const std::string text = ValidationReportToJson(*report).dump(
        2, ' ', false, nlohmann::json::error_handler_t::replace);
    std::printf("%s\n", text.c_str());
  } else if (!args.quiet) {
    std::fputs(FormatValidationText(*report).c_str(), stdout);
  }
  return report->usable ? cli::kExitOk : cli::kExitFailed;
}

}  // namespace rio10
