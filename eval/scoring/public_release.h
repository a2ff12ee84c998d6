// What the leaderboard publishes of a test-split job (docs/SECURITY.md, "Per-frame test
// truth"): no statistic over fewer than min_frames ground-truth frames, the
// precision/recall curve in buckets of at least that many frames, and no group that is the
// difference of published groups. `rio10 eval` publishes everything (no release).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace rio10 {

// 100 frames: one frame then moves a published fraction by at most 0.01, and a score over
// fewer frames would say little about a method anyway.
inline constexpr std::size_t kPublicReleaseMinFrames = 100;

struct PublicRelease {
  std::size_t min_frames = kPublicReleaseMinFrames;
};

enum class Withholding { kPublished, kTooFewFrames, kProtectsASmallGroup };

// The groups of one partition of a published parent of `parent_frames` frames (frames in
// no group are allowed) to withhold: each group of 0 < frames < min_frames, then the smallest
// published ones until the parent's frames outside the published groups number 0 or at least
// min_frames, so that no aggregate over fewer frames is the parent minus published groups.
// An empty group is never withheld: it has nothing to hide.
std::vector<Withholding> WithheldGroups(std::span<const std::size_t> group_frames,
                                        std::size_t parent_frames, std::size_t min_frames);

// The `withheld` text of the summary: "fewer than 100 frames", "fewer than 100 predicted
// frames" (what = "predicted frames"), "protects a group of fewer than 100 frames".
std::string WithheldReason(Withholding why, std::size_t min_frames,
                           const std::string& what = "frames");

}  // namespace rio10
