#include "eval/scoring/evaluate_pose_file.h"

#include <cstdio>
#include <string>

#include "eval/formats/pose_file_problems.h"

namespace rio10 {
namespace {

// Frames without a stats.txt row are left out of the challenge filters: say so (a stats.txt
// of the other split gives empty filters otherwise without a word).
void WarnAboutFramesWithoutStats(const EvaluationResult& result, const EvaluateOptions& options,
                                 const std::string& verb) {
  const nlohmann::json& s = result.summary;
  if (!s.contains("stats") || !s["stats"].is_object()) return;
  const auto without = s["stats"].value("frames_without_stats", std::size_t{0});
  if (without == 0) return;
  const std::string stats = options.stats_file ? options.stats_file->string() : "";
  std::fprintf(stderr,
               "%s: warning: %s: %zu of %zu ground-truth frames have no row; the "
               "challenge filters and change correlation count only the %zu with one\n",
               verb.c_str(), stats.c_str(), without,
               s["frames"].value("ground_truth", std::size_t{0}),
               s["stats"].value("frames_with_stats", std::size_t{0}));
}

// The convention hints: the file is scored as read, but the user is told what looks wrong.
void PrintConventionWarnings(const EvaluationResult& result, const PoseFile& file,
                             const std::string& verb) {
  for (const ConventionWarning& w : result.warnings) {
    std::fprintf(stderr, "%s: warning: %s: %s [%s]\n  hint: %s\n", verb.c_str(), file.name.c_str(),
                 w.message.c_str(), w.code.c_str(), w.hint.c_str());
  }
}

}  // namespace

Expected<PoseFile> ReadPredictionFile(const Dataset& dataset,
                                      const std::filesystem::path& predictions,
                                      const PoseFileOptions& parse_options, Split split) {
  PoseFileOptions bounded = parse_options;
  if (!bounded.split_frames) {
    // Far more lines than the benchmark has frames (val and test: a file of both splits is
    // fine) are refused before parsing (MaxPoseFileLines); a split that cannot be listed is
    // reported by Evaluate.
    Expected<std::vector<FrameId>> frames = dataset.ListFrames(split);
    const Split other = split == Split::kVal ? Split::kTest : Split::kVal;
    Expected<std::vector<FrameId>> other_frames = dataset.ListFrames(other);
    if (frames.ok()) {
      bounded.split_frames = frames->size() + (other_frames.ok() ? other_frames->size() : 0);
    }
  }
  Expected<PoseFile> file = ReadPoseFile(predictions, bounded);
  if (!file) return file.error();
  std::fputs(FormatPoseFileProblems(*file).c_str(), stderr);
  if (!file->usable()) {
    return Error{predictions.string() + " is unusable (" + std::to_string(file->error_count()) +
                 " errors, " + std::to_string(file->records.size()) + " usable lines)"};
  }
  return file;
}

void PrintEvaluationWarnings(const EvaluationResult& result, const PoseFile& file,
                             const EvaluateOptions& options, const std::string& verb) {
  WarnAboutFramesWithoutStats(result, options, verb);
  PrintConventionWarnings(result, file, verb);
}

Expected<EvaluationResult> EvaluatePoseFileToFolder(const Dataset& dataset,
                                                    const std::filesystem::path& predictions,
                                                    const PoseFileOptions& parse_options,
                                                    const EvaluateOptions& options,
                                                    const std::filesystem::path& out_dir) {
  Expected<PoseFile> file = ReadPredictionFile(dataset, predictions, parse_options, options.split);
  if (!file) return file.error();
  Expected<EvaluationResult> result = Evaluate(dataset, *file, options);
  if (!result) return result.error();
  PrintEvaluationWarnings(*result, *file, options, "rio10 eval");
  if (Status s = WriteEvaluationOutputs(*result, out_dir); !s) return s.error();
  return result;
}

}  // namespace rio10
