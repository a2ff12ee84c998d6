// `rio10 validate`: checks a pose file against the frames of a split (docs/FORMATS.md#pose-files)
// and prints the report (submissions/validation.h) as text or JSON.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "submissions/validate_inputs.h"
#include "submissions/verbs.h"

namespace rio10 {
namespace {

struct ValidateArguments {
  std::string split_name, ground_truth_path, data_root, prediction_path;
  std::string convention_name{PoseConventionName(PoseConvention::kCameraToWorld)};
  bool json = false;
  std::size_t max_problems = 100;
};

void AddValidateOptions(CLI::App& app, ValidateArguments& args) {
  app.add_option("--split", args.split_name, "the evaluated split: val or test")
      ->required()
      ->check(CLI::IsMember({"val", "test"}));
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
  app.add_option("--convention", args.convention_name,
                 "how PRED's poses are written: camera-to-world (RIO10, default), "
                 "world-to-camera (same 8 columns, inverted on reading) or kapture "
                 "(trajectories.txt `timestamp, device_id, qw, qx, qy, qz, tx, ty, tz`, "
                 "world-to-camera; device_id = sequence id such as seq02_03, timestamp = frame "
                 "index)")
      ->capture_default_str()
      ->check(CLI::IsMember({"camera-to-world", "world-to-camera", "kapture"}));
  app.add_flag("--json", args.json,
               "print the report as JSON (schemas/validation_report.schema.json) instead of text");
  app.add_option("--max-problems", args.max_problems,
                 "problems listed at most (the rest are counted)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  app.add_option("PRED", args.prediction_path, "the pose file to check (.gz accepted)")->required();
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (args.ground_truth_path.empty() == args.data_root.empty()) {
    std::fprintf(stderr,
                 "rio10 validate: give exactly one of --ground-truth FILE or --data ROOT\n");
    return 2;
  }
  if (!FileExists(args.prediction_path, "PRED")) return 2;
  if (!args.ground_truth_path.empty() && !FileExists(args.ground_truth_path, "--ground-truth")) {
    return 2;
  }
  std::optional<Dataset> dataset;
  if (!args.data_root.empty()) {
    auto opened = Dataset::Open(args.data_root);
    if (!opened) {
      std::fprintf(stderr, "rio10 validate: %s\n", opened.message().c_str());
      return 2;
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
    return 1;
  }
  if (args.json) {
    const std::string text = ValidationReportToJson(*report).dump(
        2, ' ', false, nlohmann::json::error_handler_t::replace);
    std::printf("%s\n", text.c_str());
  } else {
    std::fputs(FormatValidationText(*report).c_str(), stdout);
  }
  return report->usable ? 0 : 1;
}

}  // namespace rio10
