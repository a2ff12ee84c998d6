// Sequence-batched re-localization (thesis Fig. 8.7; the official
// compute_batched_relocalizations.py), docs/METRICS.md#sequences: each frame's pose is
// refined with the relocalized poses of the previous frames, mapped into it by the known
// camera motion, clustered, and blended. Poses are camera-to-world throughout.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "metrics/camera.h"

namespace rio10 {

struct PoseClusterOptions {
  // Two poses are close when both separations are strictly below these (the official 5 deg
  // and 5 cm).
  double max_angle_deg = 5.0;
  double max_translation_m = 0.05;
};

// One frame of a sequence.
struct SequenceFrame {
  int index = 0;                   // the frame index in the sequence (frame-NNNNNN)
  std::optional<Pose> tracking;    // world_from_cam of the tracking trajectory; none: unknown
  std::optional<Pose> prediction;  // the relocalized pose; none: not predicted (or NaN)
};

// The relocalized pose of frame t, `reloc_from_cam_t`, as if it had been computed from frame
// i: reloc_T_i = reloc_T_t * inv(inv(w_T_i) * w_T_t), with w_T the tracking poses.
Pose MapIntoFrame(const Pose& reloc_from_cam_t, const Pose& tracking_t, const Pose& tracking_i);

// Angle of rotation between two poses in degrees, [0, 180].
double RotationSeparationDeg(const Pose& a, const Pose& b);

// Greedy clustering in input order: a pose joins the first cluster (in opening order) holding
// any pose close to it, else opens a new cluster. Each cluster lists its members' indices.
std::vector<std::vector<std::size_t>> ClusterPoses(const std::vector<Pose>& poses,
                                                   const PoseClusterOptions& options = {});

struct RefinedFrame {
  std::optional<Pose> pose;      // the refined pose, or the slot's own prediction, or none
  std::size_t window_poses = 0;  // contributing poses of the window (0: pose is the prediction)
  std::size_t cluster_size = 0;  // poses in the largest cluster (blended into `pose`)
};

// The refined pose of every frame (`frames` in increasing index order) for windows of
// `length` (>= 1) frame indices: frame i's window holds the frames of index
// index_i - length + 1 .. index_i (fewer at the sequence start; an index that is not in
// `frames` is a frame without a pose, as in the official script). Each window frame with a
// prediction and a tracking pose (when frame i has a tracking pose) contributes its pose
// mapped into frame i, in index order; the result is the DLB (dual_quaternion.h) of the
// largest cluster, the earliest opened one on ties. With no contributing pose the frame keeps
// its own prediction (none stays none).
std::vector<RefinedFrame> RefineSequence(const std::vector<SequenceFrame>& frames,
                                         std::size_t length,
                                         const PoseClusterOptions& options = {});

}  // namespace rio10
