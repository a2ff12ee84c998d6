#include "eval/scoring/public_release.h"

namespace rio10 {

std::vector<Withholding> WithheldGroups(std::span<const std::size_t> group_frames,
                                        std::size_t parent_frames, std::size_t min_frames) {
  std::vector<Withholding> out(group_frames.size(), Withholding::kPublished);
  std::size_t published = 0;
  for (std::size_t i = 0; i < group_frames.size(); ++i) {
    if (group_frames[i] > 0 && group_frames[i] < min_frames) {
      out[i] = Withholding::kTooFewFrames;
    } else {
      published += group_frames[i];
    }
  }
  while (true) {
    const std::size_t rest = parent_frames > published ? parent_frames - published : 0;
    if (rest == 0 || rest >= min_frames) break;
    std::size_t smallest = group_frames.size();
    for (std::size_t i = 0; i < group_frames.size(); ++i) {
      if (out[i] != Withholding::kPublished || group_frames[i] == 0) continue;
      if (smallest == group_frames.size() || group_frames[i] < group_frames[smallest]) {
        smallest = i;
      }
    }
    if (smallest == group_frames.size()) break;  // the parent itself is small: its caller's rule
    out[smallest] = Withholding::kProtectsASmallGroup;
    published -= group_frames[smallest];
  }
  return out;
}

std::string WithheldReason(Withholding why, std::size_t min_frames, const std::string& what) {
  const std::string count = std::to_string(min_frames);
  switch (why) {
    case Withholding::kPublished:
      return "";
    case Withholding::kTooFewFrames:
      return "fewer than " + count + " " + what;
    case Withholding::kProtectsASmallGroup:
      return "protects a group of fewer than " + count + " frames";
  }
  return "";
}

}  // namespace rio10
