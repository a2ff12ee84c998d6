// The pose-file side of the sequence refinement (metrics/sequence_refinement.h,
// docs/METRICS.md#sequences): groups prediction and tracking records by sequence, lays them
// out in frame-index order and refines every frame with windows of one length.
#pragma once

#include <cstddef>
#include <vector>

#include "eval/formats/pose_file.h"
#include "metrics/sequence_refinement.h"

namespace rio10 {

struct RefinedPredictions {
  std::vector<PoseRecord> records;  // camera-to-world, in frame order, no confidence, line 0
  std::size_t blended = 0;          // frames whose pose is a blend of their window's cluster
  std::size_t filled = 0;           // of those, frames without a prediction of their own
  std::size_t kept = 0;             // frames that kept their own prediction (nothing to blend)
  std::size_t untracked = 0;        // of those, predicted frames without a tracking pose
};

// The frames of a sequence are those in either list, by frame index; the window of frame i is
// the `length` indices i - length + 1 .. i (fewer at the start; an index without a prediction
// or a tracking pose contributes nothing: RefineSequence). Every frame with a tracking pose
// and at least one contributing pose in its window gets the refined pose; every other
// predicted frame keeps its prediction. Sequences are independent: a window never crosses
// into another sequence.
RefinedPredictions RefinePredictions(const std::vector<PoseRecord>& predictions,
                                     const std::vector<PoseRecord>& tracking, std::size_t length,
                                     const PoseClusterOptions& options = {});

}  // namespace rio10
