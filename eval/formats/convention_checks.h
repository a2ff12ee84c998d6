// Convention checks of a pose file against ground truth (docs/FORMATS.md, "Convention
// checks"): two common mistakes that parse cleanly but score as nonsense.
//   - inverted poses: world-to-camera poses read as camera-to-world (or the reverse);
//   - quaternion order: `x y z w` (scipy's as_quat, ROS, Eigen's coeffs()) read as `w x y z`.
// Used by `rio10 validate`, `rio10 eval` and the leaderboard's uploads (both splits). Each check
// is a hint (a warning), never a refusal.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "eval/formats/pose_file.h"

namespace rio10 {

struct ConventionCheckOptions {
  // Both checks: at least this many frames with a prediction and ground truth.
  std::size_t min_frames = 5;
  // Inverted poses: the median translation error as read at least `min_median_dt_m`, and with
  // every pose inverted below `inverted_ratio` times that.
  double min_median_dt_m = 0.1;
  double inverted_ratio = 0.5;
  // Quaternion order: the median rotation error as read at least `min_median_dr_deg`, with the
  // quaternion reordered below `reordered_ratio` times that, and lower on most (more than half)
  // of the frames.
  double min_median_dr_deg = 20;
  double reordered_ratio = 0.5;
};

// Median translation error (metres) over frames with both a prediction and ground truth, for
// the poses as read and with each pose inverted.
struct InversionCheck {
  std::size_t frames = 0;
  double median_dt_m_as_given = 0;
  double median_dt_m_inverted = 0;
  bool looks_inverted = false;
};

// Median rotation error (degrees) over frames with both a prediction and ground truth, for the
// quaternion as read (`qw qx qy qz`) and read as `qx qy qz qw` (the columns as written, before
// the file's convention is applied).
struct QuaternionOrderCheck {
  std::size_t frames = 0;
  double median_dr_deg_as_read = 0;
  double median_dr_deg_reordered = 0;
  std::size_t frames_better_reordered = 0;  // frames whose error is lower reordered
  bool looks_xyzw = false;
};

// `records`: the parsed poses (camera-to-world); `ground_truth`: camera-to-world poses.
InversionCheck CheckInversion(const std::vector<PoseRecord>& records,
                              const std::vector<PoseRecord>& ground_truth,
                              const ConventionCheckOptions& options = {});
// `convention`: how the file was read (the reordering applies to the columns as written).
QuaternionOrderCheck CheckQuaternionOrder(const std::vector<PoseRecord>& records,
                                          const std::vector<PoseRecord>& ground_truth,
                                          PoseConvention convention,
                                          const ConventionCheckOptions& options = {});

// One hint: `code` is "inverted-poses" or "quaternion-order".
struct ConventionWarning {
  std::string code;
  std::string message;
  std::string hint;
};

struct ConventionChecks {
  InversionCheck inversion;
  QuaternionOrderCheck quaternion_order;
};
ConventionChecks RunConventionChecks(const std::vector<PoseRecord>& records,
                                     const std::vector<PoseRecord>& ground_truth,
                                     PoseConvention convention,
                                     const ConventionCheckOptions& options = {});

// The hints of the checks that fired, in the order inverted-poses, quaternion-order.
// `withhold_numbers` (hidden test ground truth): the messages state the finding only, without
// medians or frame counts.
std::vector<ConventionWarning> ConventionWarnings(const ConventionChecks& checks,
                                                  PoseConvention convention, bool withhold_numbers);

}  // namespace rio10
