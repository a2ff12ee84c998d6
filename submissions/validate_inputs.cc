#include "submissions/validate_inputs.h"

#include <algorithm>
#include <string>
#include <utility>

#include "eval/dataset/ground_truth.h"

namespace rio10 {

Expected<ValidationReference> ReferenceFromGroundTruthFile(const std::filesystem::path& path,
                                                           Split split) {
  const Benchmark& benchmark = Benchmark::Official();
  Expected<std::vector<PoseRecord>> truth = ReadGroundTruthFile(
      path, benchmark.Sequences(split), "the " + std::string(SplitName(split)) + " split");
  if (!truth) return truth.error();
  ValidationReference reference;
  reference.benchmark = &benchmark;
  reference.ground_truth = std::move(*truth);
  for (const PoseRecord& record : reference.ground_truth) {
    reference.split_frames.push_back(record.frame);
  }
  return reference;
}

Expected<ValidationReference> ReferenceFromDataset(const Dataset& dataset, Split split) {
  Expected<std::vector<FrameId>> frames = dataset.ListFrames(split);
  if (!frames) return frames.error();
  return ValidationReference{std::move(*frames), {}, &dataset.benchmark()};
}

std::vector<PoseRecord> SampleGroundTruth(const Dataset& dataset, const PoseFile& predictions,
                                          std::size_t max_samples) {
  std::vector<FrameId> sample;
  const std::size_t count = predictions.records.size();
  const std::size_t step = std::max<std::size_t>(1, count / max_samples);
  for (std::size_t i = 0; i < count; i += step) sample.push_back(predictions.records[i].frame);
  Expected<std::vector<PoseRecord>> truth =
      ReadGroundTruthPoses(dataset, sample, MissingPose::kSkip);
  return truth ? std::move(*truth) : std::vector<PoseRecord>{};
}

Expected<ValidationReport> ValidatePredictionFile(const ValidationRequest& request) {
  Expected<ValidationReference> reference =
      request.dataset != nullptr
          ? ReferenceFromDataset(*request.dataset, request.split)
          : ReferenceFromGroundTruthFile(request.ground_truth, request.split);
  if (!reference) return reference.error();
  PoseFileOptions parse_options = request.parse_options;
  if (!parse_options.split_frames) {
    // The line bound counts both splits where the dataset lists them (a file of both is fine).
    std::size_t frames = reference->split_frames.size();
    if (request.dataset != nullptr) {
      const Split other = request.split == Split::kVal ? Split::kTest : Split::kVal;
      if (const auto listed = request.dataset->ListFrames(other); listed.ok()) {
        frames += listed->size();
      }
    }
    parse_options.split_frames = frames;
  }
  Expected<PoseFile> predictions = ReadPoseFile(request.predictions.string(), parse_options);
  if (!predictions) return predictions.error();  // unreadable, broken gzip, too many lines
  predictions->name = request.predictions.string();
  if (request.dataset != nullptr) {
    reference->ground_truth = SampleGroundTruth(*request.dataset, *predictions);
  }
  ValidationOptions options;
  options.benchmark = reference->benchmark;
  const std::vector<PoseRecord>& truth = reference->ground_truth;
  return ValidatePoseFile(*predictions, request.split, reference->split_frames,
                          truth.empty() ? nullptr : &truth, options);
}

}  // namespace rio10
