#include "eval/scoring/sequence_predictions.h"

#include <map>

namespace rio10 {

RefinedPredictions RefinePredictions(const std::vector<PoseRecord>& predictions,
                                     const std::vector<PoseRecord>& tracking, std::size_t length,
                                     const PoseClusterOptions& options) {
  // Ordered maps: sequences, then frames in index order (the order of the output too).
  std::map<SequenceId, std::map<int, SequenceFrame>> by_sequence;
  const auto slot = [&](const FrameId& frame) -> SequenceFrame& {
    SequenceFrame& f = by_sequence[frame.sequence][frame.index];
    f.index = frame.index;
    return f;
  };
  for (const PoseRecord& r : tracking) slot(r.frame).tracking = r.world_from_cam;
  for (const PoseRecord& r : predictions) slot(r.frame).prediction = r.world_from_cam;
  std::map<SequenceId, std::vector<SequenceFrame>> sequences;
  for (auto& [sequence, frames] : by_sequence) {
    for (auto& [index, frame] : frames) sequences[sequence].push_back(frame);
  }
  RefinedPredictions out;
  for (const auto& [sequence, frames] : sequences) {
    const std::vector<RefinedFrame> refined = RefineSequence(frames, length, options);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (!refined[i].pose) continue;
      if (refined[i].window_poses > 0) {
        ++out.blended;
        out.filled += !frames[i].prediction.has_value();
      } else {
        ++out.kept;
        out.untracked += !frames[i].tracking.has_value();
      }
      PoseRecord record;
      record.frame = {sequence, frames[i].index};
      record.world_from_cam = *refined[i].pose;
      out.records.push_back(record);
    }
  }
  return out;
}

}  // namespace rio10
