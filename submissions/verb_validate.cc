// `rio10 validate`: checks a pose file against the frames of a split (SPEC section 3) and
// prints the report (submissions/validation.h) as text or JSON.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "eval/dataset/dataset.h"
#include "eval/dataset/ground_truth.h"
#include "eval/formats/pose_file.h"
#include "submissions/validation.h"
#include "submissions/verbs.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxGroundTruthSamples = 200;  // pose.txt files read for the inverted hint

bool FileExists(const std::string& path, const char* what) {
  std::error_code ec;
  if (fs::exists(path, ec)) return true;
  std::fprintf(stderr, "rio10 validate: %s '%s': file not found\n", what, path.c_str());
  return false;
}

// Ground-truth poses of up to kMaxGroundTruthSamples predicted frames, from the dataset's
// per-frame pose.txt files (val has them, test does not): enough for the inverted-poses hint.
std::vector<PoseRecord> SampleGroundTruth(const Dataset& dataset, const PoseFile& predictions) {
  std::vector<FrameId> sample;
  const std::size_t count = predictions.records.size();
  const std::size_t step = std::max<std::size_t>(1, count / kMaxGroundTruthSamples);
  for (std::size_t i = 0; i < count; i += step) sample.push_back(predictions.records[i].frame);
  Expected<std::vector<PoseRecord>> truth =
      ReadGroundTruthPoses(dataset, sample, MissingPose::kSkip);
  return truth ? std::move(*truth) : std::vector<PoseRecord>{};
}

}  // namespace

int RunValidate(int argc, char** argv) {
  CLI::App app{
      "Check a pose file (frame_id qw qx qy qz tx ty tz [confidence], camera-to-world; SPEC "
      "section 3, docs/FORMATS.md) against the frames of a split: every problem with its line "
      "number and a hint, frames outside the split (ignored), frames of the split without a "
      "pose (not predicted: they count as failures), per-sequence coverage, and a hint when the "
      "poses look inverted. Exit code 0: usable (warnings allowed), 1: not usable, 2: bad "
      "arguments.",
      "rio10 validate"};
  std::string split_name;
  std::string ground_truth_path;
  std::string data_root;
  std::string convention_name(PoseConventionName(PoseConvention::kCameraToWorld));
  bool json = false;
  std::size_t max_problems = 100;
  std::string prediction_path;
  app.add_option("--split", split_name, "the evaluated split: val or test")
      ->required()
      ->check(CLI::IsMember({"val", "test"}));
  auto* gt_option = app.add_option(
      "--ground-truth", ground_truth_path,
      "a ground-truth pose file (camera-to-world, like the official GT_RIO10.txt; .gz accepted): "
      "its frames of the split's sequences are the expected frames, and its poses enable the "
      "inverted-poses hint");
  auto* data_option = app.add_option(
      "--data", data_root,
      "a RIO10 dataset ROOT (SPEC section 2): the expected frames are the frames found in the "
      "split's sequence folders; the inverted-poses hint uses a sample of their pose.txt files "
      "when present (val)");
  gt_option->excludes(data_option);
  app.add_option("--convention", convention_name,
                 "how PRED's poses are written: camera-to-world (RIO10, default), "
                 "world-to-camera (same 8 columns, inverted on reading) or kapture "
                 "(trajectories.txt `timestamp, device_id, qw, qx, qy, qz, tx, ty, tz`, "
                 "world-to-camera; device_id = sequence id such as seq02_03, timestamp = frame "
                 "index)")
      ->capture_default_str()
      ->check(CLI::IsMember({"camera-to-world", "world-to-camera", "kapture"}));
  app.add_flag("--json", json,
               "print the report as JSON (schemas/validation_report.schema.json) instead of text");
  app.add_option("--max-problems", max_problems, "problems listed at most (the rest are counted)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  app.add_option("PRED", prediction_path, "the pose file to check (.gz accepted)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (ground_truth_path.empty() == data_root.empty()) {
    std::fprintf(stderr,
                 "rio10 validate: give exactly one of --ground-truth FILE or --data ROOT\n");
    return 2;
  }
  const Split split = *ParseSplit(split_name);
  if (!FileExists(prediction_path, "PRED")) return 2;

  std::vector<FrameId> split_frames;
  std::vector<PoseRecord> ground_truth;
  std::optional<Dataset> dataset;
  const Benchmark* benchmark = &Benchmark::Official();
  if (!ground_truth_path.empty()) {
    if (!FileExists(ground_truth_path, "--ground-truth")) return 2;
    Expected<std::vector<PoseRecord>> truth = ReadGroundTruthFile(
        ground_truth_path, benchmark->Sequences(split), "the " + split_name + " split");
    if (!truth) {
      std::fprintf(stderr, "rio10 validate: %s\n", truth.message().c_str());
      return 1;
    }
    ground_truth = std::move(*truth);
    for (const PoseRecord& record : ground_truth) split_frames.push_back(record.frame);
  } else {
    auto opened = Dataset::Open(data_root);
    if (!opened) {
      std::fprintf(stderr, "rio10 validate: %s\n", opened.message().c_str());
      return 2;
    }
    dataset = std::move(*opened);
    benchmark = &dataset->benchmark();
    auto frames = dataset->ListFrames(split);
    if (!frames) {
      std::fprintf(stderr, "rio10 validate: %s\n", frames.message().c_str());
      return 1;
    }
    split_frames = std::move(*frames);
  }

  PoseFileOptions parse_options;
  parse_options.convention = *ParsePoseConvention(convention_name);
  parse_options.max_problems = max_problems;
  auto predictions = ReadPoseFile(prediction_path, parse_options);
  if (!predictions) {  // unreadable or broken gzip: the input is unusable
    std::fprintf(stderr, "rio10 validate: %s\n", predictions.message().c_str());
    return 1;
  }
  predictions->name = prediction_path;
  if (dataset) ground_truth = SampleGroundTruth(*dataset, *predictions);

  ValidationOptions options;
  options.benchmark = benchmark;
  const ValidationReport report = ValidatePoseFile(
      *predictions, split, split_frames, ground_truth.empty() ? nullptr : &ground_truth, options);
  if (json) {
    const std::string text = ValidationReportToJson(report).dump(
        2, ' ', false, nlohmann::json::error_handler_t::replace);
    std::printf("%s\n", text.c_str());
  } else {
    std::fputs(FormatValidationText(report).c_str(), stdout);
  }
  return report.usable ? 0 : 1;
}

}  // namespace rio10
