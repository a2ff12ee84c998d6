// `rio10 sequences`: the refined pose file of a method over sequences of frames (thesis
// Fig. 8.7; metrics/sequence_refinement.h, eval/scoring/sequence_predictions.h,
// docs/METRICS.md#sequences).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/dataset/ground_truth.h"
#include "eval/formats/pose_file_problems.h"
#include "eval/scoring/sequence_predictions.h"

namespace rio10 {
namespace {

struct SequencesArguments {
  std::string prediction, tracking, root, split_name, ground_truth, out, convention_name;
  int length = 0;
  bool quiet = false;
};

void AddSequencesOptions(CLI::App& app, SequencesArguments& args) {
  app.add_option("--length", args.length,
                 "S, the window: each frame and the S - 1 frame indices before it")
      ->required()
      ->check(CLI::Range(1, 1000000));
  auto* tracking = app.add_option("--tracking", args.tracking,
                                  "the tracking trajectory, a pose file of the same frames "
                                  "(camera-to-world poses of any world: only the relative "
                                  "motion between frames is used)")
                       ->check(CLI::ExistingFile);
  auto* data = app.add_option("--data", args.root,
                              "dataset ROOT: the tracking is the ground truth of --split "
                              "(perfect tracking, as in the thesis)")
                   ->check(CLI::ExistingDirectory)
                   ->excludes(tracking);
  cli::AddSplit(app, args.split_name, {"val", "test"}, "split of the ground truth with --data");
  app.add_option("--ground-truth", args.ground_truth,
                 "with --data: the ground truth from this pose file instead of ROOT's pose.txt")
      ->check(CLI::ExistingFile)
      ->needs(data);
  cli::AddConvention(app, args.convention_name);
  cli::AddQuiet(app, args.quiet);
  app.add_option("--out", args.out, "the refined pose file OUT (written atomically)")->required();
  cli::AddPoseFile(app, args.prediction, "the prediction pose file (.gz accepted)")
      ->check(CLI::ExistingFile);
}

// Reads a pose file, printing its problems; fails when it is unusable.
Expected<PoseFile> ReadUsable(const std::string& path, PoseConvention convention) {
  PoseFileOptions options;
  options.convention = convention;
  Expected<PoseFile> file = ReadPoseFile(path, options);
  if (!file) return file.error();
  std::fputs(FormatPoseFileProblems(*file).c_str(), stderr);
  if (!file->usable()) {
    return Error{path + " is unusable (" + std::to_string(file->error_count()) + " errors, " +
                 std::to_string(file->records.size()) + " usable lines)"};
  }
  return file;
}

Expected<std::vector<PoseRecord>> Tracking(const SequencesArguments& args,
                                           PoseConvention convention) {
  if (!args.tracking.empty()) {
    Expected<PoseFile> file = ReadUsable(args.tracking, convention);
    if (!file) return file.error();
    return file->records;
  }
  auto dataset = Dataset::Open(args.root);
  if (!dataset) return dataset.error();
  std::optional<std::filesystem::path> file;
  if (!args.ground_truth.empty()) file = args.ground_truth;
  return LoadGroundTruth(*dataset, *ParseSplit(args.split_name), file);
}

}  // namespace

int RunSequences(int argc, char** argv) {
  CLI::App app{
      "Refine a method's poses over sequences of frames, as in thesis Fig. 8.7 "
      "(docs/METRICS.md#sequences): for each frame, the poses of the last S frame indices of "
      "its sequence are moved into it with the tracking's relative motion, clustered (5 deg, "
      "5 cm) and the largest cluster blended (dual quaternions). The tracking is --tracking, "
      "or with --data the split's ground truth. Writes the refined pose file for `rio10 "
      "eval`. Exit code 0: written, 1: a file is unusable, 2: bad arguments.",
      "rio10 sequences"};
  SequencesArguments args;
  AddSequencesOptions(app, args);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  if (args.tracking.empty() && args.root.empty()) {
    std::fprintf(stderr,
                 "rio10 sequences: give the tracking: --tracking TRACK.txt, or --data ROOT "
                 "(the ground truth of --split)\n");
    return cli::kExitUsage;
  }
  const PoseConvention convention = *ParsePoseConvention(args.convention_name);
  Expected<PoseFile> predictions = ReadUsable(args.prediction, convention);
  if (!predictions) {
    std::fprintf(stderr, "rio10 sequences: %s\n", predictions.message().c_str());
    return cli::kExitFailed;
  }
  Expected<std::vector<PoseRecord>> tracking = Tracking(args, convention);
  if (!tracking) {
    std::fprintf(stderr, "rio10 sequences: %s\n", tracking.message().c_str());
    return cli::kExitFailed;
  }
  const RefinedPredictions refined =
      RefinePredictions(predictions->records, *tracking, static_cast<std::size_t>(args.length));
  if (Status s = WritePoseFile(args.out, refined.records, convention); !s) {
    std::fprintf(stderr, "rio10 sequences: %s\n", s.message().c_str());
    return cli::kExitFailed;
  }
  if (refined.untracked > 0) {
    std::fprintf(stderr,
                 "rio10 sequences: warning: %zu predicted frame(s) have no tracking pose and "
                 "keep their own prediction\n",
                 refined.untracked);
  }
  if (!args.quiet) {
    std::printf(
        "windows of %d: %zu frames refined from their window (%zu without a prediction of their "
        "own), %zu kept "
        "their prediction -> %s\n",
        args.length, refined.blended, refined.filled, refined.kept, args.out.c_str());
  }
  return cli::kExitOk;
}

}  // namespace rio10
