#include "metrics/sequence_refinement.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "metrics/dual_quaternion.h"

namespace rio10 {
namespace {

bool Close(const Pose& a, const Pose& b, const PoseClusterOptions& options) {
  return RotationSeparationDeg(a, b) < options.max_angle_deg &&
         (a.translation - b.translation).norm() < options.max_translation_m;
}

}  // namespace

Pose MapIntoFrame(const Pose& reloc_from_cam_t, const Pose& tracking_t, const Pose& tracking_i) {
  const Eigen::Isometry3d i_from_t =
      tracking_i.WorldFromCam().inverse() * tracking_t.WorldFromCam();
  return Pose::FromMatrix((reloc_from_cam_t.WorldFromCam() * i_from_t.inverse()).matrix());
}

double RotationSeparationDeg(const Pose& a, const Pose& b) {
  const Eigen::Quaterniond d = b.rotation.normalized() * a.rotation.normalized().conjugate();
  return 2 * std::atan2(d.vec().norm(), std::abs(d.w())) * 180 / std::numbers::pi;
}

std::vector<std::vector<std::size_t>> ClusterPoses(const std::vector<Pose>& poses,
                                                   const PoseClusterOptions& options) {
  std::vector<std::vector<std::size_t>> clusters;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    auto joined = std::find_if(clusters.begin(), clusters.end(), [&](const auto& cluster) {
      return std::any_of(cluster.begin(), cluster.end(),
                         [&](std::size_t m) { return Close(poses[k], poses[m], options); });
    });
    if (joined != clusters.end()) {
      joined->push_back(k);
    } else {
      clusters.push_back({k});
    }
  }
  return clusters;
}

std::vector<RefinedFrame> RefineSequence(const std::vector<SequenceFrame>& frames,
                                         std::size_t length, const PoseClusterOptions& options) {
  if (length == 0) throw std::invalid_argument("RefineSequence: length must be at least 1");
  std::vector<RefinedFrame> refined(frames.size());
  std::vector<Pose> mapped;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    refined[i].pose = frames[i].prediction;
    if (!frames[i].tracking) continue;
    mapped.clear();
    const long long first_index = static_cast<long long>(frames[i].index) + 1 -
                                  static_cast<long long>(std::min<std::size_t>(length, 1u << 30));
    std::size_t start = i;
    while (start > 0 && frames[start - 1].index >= first_index) --start;
    for (std::size_t t = start; t <= i; ++t) {
      if (!frames[t].prediction || !frames[t].tracking) continue;
      // Frame i's own pose needs no motion (mapping it would only add round-off).
      mapped.push_back(
          t == i ? *frames[t].prediction
                 : MapIntoFrame(*frames[t].prediction, *frames[t].tracking, *frames[i].tracking));
    }
    if (mapped.empty()) continue;
    const auto clusters = ClusterPoses(mapped, options);
    // max_element keeps the first of equal sizes: the earliest opened cluster on ties.
    const auto& largest =
        *std::max_element(clusters.begin(), clusters.end(),
                          [](const auto& a, const auto& b) { return a.size() < b.size(); });
    std::vector<Pose> members;
    for (const std::size_t m : largest) members.push_back(mapped[m]);
    refined[i] = {BlendPoses(members), mapped.size(), members.size()};
  }
  return refined;
}

}  // namespace rio10
