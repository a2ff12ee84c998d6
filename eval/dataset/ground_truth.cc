#include "eval/dataset/ground_truth.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <set>
#include <string>

#include "eval/formats/pose_file_problems.h"

namespace rio10 {

namespace fs = std::filesystem;

namespace {

void SortByFrame(std::vector<PoseRecord>& records) {
  std::sort(records.begin(), records.end(),
            [](const PoseRecord& a, const PoseRecord& b) { return a.frame < b.frame; });
}

}  // namespace

Expected<std::vector<PoseRecord>> ReadGroundTruthFile(const fs::path& file,
                                                      const std::vector<SequenceId>& sequences,
                                                      std::string_view selection) {
  Expected<PoseFile> parsed = ReadPoseFile(file);
  if (!parsed) return parsed.error();
  parsed->name = file.string();
  if (parsed->error_count() > 0) {
    ProblemListing listing;
    listing.errors_only = true;
    listing.max_shown = 5;
    listing.indent = "  ";
    std::string listed = FormatPoseFileProblems(*parsed, listing);
    if (!listed.empty() && listed.back() == '\n') listed.pop_back();
    return Error{file.string() + ": the ground-truth file has " +
                 std::to_string(parsed->error_count()) + " error(s):\n" + listed};
  }
  const std::set<SequenceId> selected(sequences.begin(), sequences.end());
  for (const PoseRecord& r : parsed->non_finite) {
    if (!selected.contains(r.frame.sequence)) continue;
    return Error{file.string() + ":" + std::to_string(r.line) + ": error: ground-truth pose of " +
                 r.frame.ToString() + " holds NaN or Inf: fix or remove the frame"};
  }
  std::vector<PoseRecord> records;
  for (PoseRecord& r : parsed->records) {
    if (selected.contains(r.frame.sequence)) records.push_back(std::move(r));
  }
  if (records.empty()) {
    return Error{"the ground-truth file " + file.string() + " holds no frame of " +
                 std::string(selection)};
  }
  SortByFrame(records);
  return records;
}

Expected<std::vector<PoseRecord>> ReadGroundTruthPoses(const Dataset& dataset,
                                                       const std::vector<FrameId>& frames,
                                                       MissingPose missing) {
  std::vector<std::optional<PoseRecord>> read(frames.size());
  std::vector<std::optional<Error>> errors(frames.size());
  tbb::parallel_for(std::size_t{0}, frames.size(), [&](std::size_t i) {
    const fs::path path = dataset.PosePath(frames[i]);
    std::error_code ec;
    if (missing == MissingPose::kSkip && !fs::exists(path, ec)) return;
    Expected<Pose> pose = ReadPoseMatrixFile(path);
    if (pose) {
      read[i] = PoseRecord{frames[i], *pose, std::nullopt, 0};
    } else if (missing == MissingPose::kError) {
      errors[i] = pose.error();
    }
  });
  std::vector<PoseRecord> records;
  records.reserve(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (errors[i]) {
      const bool hidden = dataset.benchmark().SplitOf(frames[i].sequence) == Split::kTest;
      return Error{errors[i]->message +
                   (hidden ? " (test ground truth is hidden: pass it with --ground-truth)" : "")};
    }
    if (read[i]) records.push_back(std::move(*read[i]));
  }
  return records;
}

Expected<std::vector<PoseRecord>> LoadGroundTruth(const Dataset& dataset, Split split,
                                                  const std::optional<fs::path>& file) {
  if (file) {
    return ReadGroundTruthFile(*file, dataset.benchmark().Sequences(split),
                               "the " + std::string(SplitName(split)) + " split");
  }
  Expected<std::vector<FrameId>> frames = dataset.ListFrames(split);
  if (!frames) return frames.error();
  Expected<std::vector<PoseRecord>> records = ReadGroundTruthPoses(dataset, *frames);
  if (!records) return records.error();
  SortByFrame(*records);
  return records;
}

}  // namespace rio10
