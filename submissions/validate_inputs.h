// What `rio10 validate` checks a pose file against (docs/FORMATS.md#pose-files): the frames of the
// split and (some of) their ground-truth poses, from a ground-truth pose file or from a dataset,
// then submissions/validation.h on the pose file read with the given options.
#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/frame_id.h"
#include "eval/formats/pose_file.h"
#include "metrics/base/expected.h"
#include "submissions/validation.h"

namespace rio10 {

struct ValidationReference {
  std::vector<FrameId> split_frames;
  std::vector<PoseRecord> ground_truth;  // camera-to-world; empty: no convention hints
  const Benchmark* benchmark = nullptr;  // names the split of ignored frames
};

// The frames of the split's sequences in a ground-truth pose file, with their poses.
Expected<ValidationReference> ReferenceFromGroundTruthFile(const std::filesystem::path& path,
                                                           Split split);
// The frames found in the split's sequence folders (no poses; see SampleGroundTruth).
Expected<ValidationReference> ReferenceFromDataset(const Dataset& dataset, Split split);

// Ground-truth poses of up to `max_samples` predicted frames (evenly spaced in file order)
// from the dataset's pose.txt files (val has them, test does not): enough for the hint.
std::vector<PoseRecord> SampleGroundTruth(const Dataset& dataset, const PoseFile& predictions,
                                          std::size_t max_samples = 200);

struct ValidationRequest {
  Split split = Split::kVal;
  std::filesystem::path ground_truth;  // a ground-truth pose file, or
  const Dataset* dataset = nullptr;    // an open dataset (exactly one of the two)
  std::filesystem::path predictions;   // the pose file to check (.gz accepted)
  PoseFileOptions parse_options;       // split_frames: the split's frames when not set
};

// Fails when an input cannot be read, or the pose file has far more lines than the split has
// frames (MaxPoseFileLines, checked before parsing); a bad pose file is a report that is not
// usable.
Expected<ValidationReport> ValidatePredictionFile(const ValidationRequest& request);

}  // namespace rio10
