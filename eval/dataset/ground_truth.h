// The ground truth of a split, loaded one way for every user: `rio10 eval`, `rio10 validate`,
// `rio10 stats` and the leaderboard (docs/FORMATS.md, "Ground truth"). Poses are camera-to-world.
#pragma once

#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/dataset/dataset.h"
#include "eval/formats/frame_id.h"
#include "eval/formats/pose_file.h"
#include "metrics/base/expected.h"

namespace rio10 {

// The records of `sequences` in a ground-truth pose file (the official GT_RIO10.txt, the
// hidden test_gt.txt; .gz accepted), sorted by frame id; records of other sequences are
// ignored. Errors name the file and line: unreadable, any error line (the first five are
// listed), a NaN/Inf pose of a selected frame (it would silently leave the split), no frame
// of `sequences` at all (the message names them as `selection`, e.g. "the val split").
Expected<std::vector<PoseRecord>> ReadGroundTruthFile(const std::filesystem::path& file,
                                                      const std::vector<SequenceId>& sequences,
                                                      std::string_view selection);

enum class MissingPose { kError, kSkip };

// The poses of `frames` from the dataset's per-frame pose.txt files (read in parallel), in
// the order of `frames`. A missing or unreadable pose.txt is an error naming it (for a test
// frame with the hint that the test poses are hidden), or with kSkip leaves the frame out.
Expected<std::vector<PoseRecord>> ReadGroundTruthPoses(const Dataset& dataset,
                                                       const std::vector<FrameId>& frames,
                                                       MissingPose missing = MissingPose::kError);

// The ground truth of `split`: the records of the split's sequences (per the dataset's
// benchmark) in `file` when given, else the pose.txt files of the split's frames in the
// dataset; sorted by frame id.
Expected<std::vector<PoseRecord>> LoadGroundTruth(const Dataset& dataset, Split split,
                                                  const std::optional<std::filesystem::path>& file);

}  // namespace rio10
