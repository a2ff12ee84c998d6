// Object-aligned failures (thesis Tbl. 8.2 and Fig. 8.6; docs/METRICS.md, "Object-aligned
// failures"): the frames whose predicted pose fails globally (DCRE >= 0.15) but fits a moved
// object, i.e. was computed with respect to the object rather than the scene. For a re-scan
// frame with true pose P (camera-to-world) and a moved instance with rigid motion T
// (3RScan.json, reference into re-scan, in the world frame the RIO10 poses share), the
// object-aligned pose is P_obj = inv(T) * P: the camera that sees the object where it stood in
// the reference scan exactly as P sees it in the re-scan. The frame counts when, for an
// instance covering at least min_object_share of the frame's valid-depth pixels, the DCRE of
// the prediction against P_obj over that object's pixels only is below the threshold.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "eval/dataset/dataset.h"
#include "eval/formats/frame_id.h"
#include "eval/formats/pose_file.h"
#include "metrics/base/expected.h"
#include "metrics/base/image.h"
#include "metrics/camera.h"
#include "metrics/recall_summary.h"

namespace rio10 {

// 5%: an object that small rarely drives a whole pose estimate (the thesis' example is a bed
// filling the view), and below it a few dozen pixels would decide the masked DCRE.
inline constexpr double kObjectAlignedMinObjectShare = 0.05;
inline constexpr double kObjectAlignedDcre = 0.15;  // DCRE(0.15), globally and on the object

// Instance images of one sequence's frames that have none on disk (rendered at the true pose).
// Render() is called from several threads at once.
class SequenceInstanceRenderer {
 public:
  virtual ~SequenceInstanceRenderer() = default;
  // The instance id of each pixel of a width x height image (k in those pixels), 0 = none.
  virtual InstanceImage Render(const Intrinsics& k, const Pose& world_from_cam) const = 0;
  // Per instance id, a box holding every point of the instance a rendered pixel can show; an
  // id without box is never rendered.
  virtual const std::map<int, Eigen::AlignedBox3d>& InstanceBoxes() const = 0;
};
// Makes the renderer of a sequence whose models/seqXX_YY/labels.ply exists; errors: an
// unreadable mesh. Injected so that the pipeline links no renderer (`rio10 eval` stays lean):
// object_aligned_labels_render.h has the one of labels.ply.
using InstanceImageRenderer =
    std::function<Expected<std::unique_ptr<SequenceInstanceRenderer>>(const Dataset&, SequenceId)>;

struct ObjectAlignedOptions {
  std::filesystem::path annotations;  // 3RScan.json; a missing file: not available
  double min_object_share = kObjectAlignedMinObjectShare;
  double dcre_threshold = kObjectAlignedDcre;
  bool behind_camera_counts_as_failure = false;  // the DCRE option of the evaluation
  bool quiet = true;                             // no progress line
  // Renders what semantics/ lacks; empty: such frames make the figure not available.
  InstanceImageRenderer instance_renderer;
  // Where the ground truth came from (nullopt: the per-frame pose.txt files), for the render
  // command named when an instance image is missing and no renderer is set.
  std::optional<std::filesystem::path> ground_truth_file;
};

// P_obj = inv(T) * P for the camera-to-world pose P and T = rescan_from_reference.
Pose ObjectAlignedPose(const Pose& world_from_cam, const Eigen::Matrix4d& rescan_from_reference);

// One frame that counts: the moved instance it fits (re-scan id), that instance's share of the
// valid-depth pixels, the global DCRE and the DCRE over the object against P_obj.
struct ObjectAlignedFrame {
  FrameId frame;
  int instance = 0;
  double object_share = 0;
  double dcre = 0;
  double object_dcre = 0;
};

struct ObjectAlignedScene {
  int scene = 0;
  std::size_t frames = 0;  // ground-truth frames of the scene in the split
  std::size_t count = 0;
  std::optional<std::string> not_available;  // why the scene's figure cannot be given
};

struct ObjectAlignedResult {
  std::size_t frames = 0;           // N, the ground-truth frames
  std::size_t count = 0;            // frames that count (meaningful only when available)
  std::size_t candidates = 0;       // globally failed frames of re-scans with moved instances
  std::size_t images_read = 0;      // instance images read from semantics/
  std::size_t images_rendered = 0;  // instance images rendered from labels.ply
  // Frames without an instance image on disk where no moved object's box, projected, covers
  // enough valid-depth pixels to reach the minimum share: decided (not counted) unrendered.
  std::size_t images_ruled_out = 0;
  std::vector<ObjectAlignedFrame> detected;   // benchmark order
  std::vector<ObjectAlignedScene> per_scene;  // scene order
  // Set when some frame cannot be decided (no 3RScan.json, a re-scan it does not list, no
  // instance image and no labels.ply): the figure is then not available, never 0.
  std::optional<std::string> not_available;
};

// Reads the depth map of a ground-truth frame (the evaluation's source: PNG or depth store).
using ReadFrameDepth = std::function<Status(const FrameId&, DepthImage*)>;

// `prediction_of` and `scores` are parallel to `truth` (null / not predicted: not scored).
// Instance images: ROOT/semantics/seqXX_YY/frame-NNNNNN.instances.png when present (nearest
// pixel when its size differs from the depth map), else, when ROOT/models/seqXX_YY/labels.ply
// exists, from options.instance_renderer at the true pose; without either: not available.
// Errors: 3RScan.json present but malformed, an unreadable instance image, a renderer error.
// Runs in the calling TBB arena.
Expected<ObjectAlignedResult> FindObjectAlignedFailures(
    const Dataset& dataset, const std::vector<PoseRecord>& truth,
    const std::vector<const PoseRecord*>& prediction_of, const std::vector<FrameScore>& scores,
    const std::map<SequenceId, Intrinsics>& intrinsics, const ReadFrameDepth& read_depth,
    const ObjectAlignedOptions& options);

// The command that writes the instance images of `sequence` where the evaluation reads them
// (`rio10 render --semantics-names`, at the poses of `ground_truth_file` or of the sequence
// folder, at `intrinsics` and its image size); full paths, so it runs from any folder.
std::string RenderInstancesCommand(const Dataset& dataset, SequenceId sequence,
                                   const Intrinsics& intrinsics,
                                   const std::optional<std::filesystem::path>& ground_truth_file);

namespace object_aligned_internal {
// An upper bound on the valid-depth pixels that can show what lies in `box`: those in the
// rectangle around its projected corners (one pixel of margin for rounding); nullopt when a
// corner is not in front of the camera (the projection is then unbounded). Frames without an
// instance image are rendered only when some moved instance's bound reaches the minimum share.
std::optional<std::int64_t> ValidPixelsInProjectedBox(const DepthImage& depth, const Intrinsics& k,
                                                      const Pose& world_from_cam,
                                                      const Eigen::AlignedBox3d& box);
}  // namespace object_aligned_internal

}  // namespace rio10
