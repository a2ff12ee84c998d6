#include "eval/formats/convention_checks.h"

#include <algorithm>
#include <cstdio>
#include <unordered_map>
#include <utility>

#include "metrics/pose_error.h"
#include "metrics/recall_summary.h"

namespace rio10 {
namespace {

double MedianOrZero(std::vector<double> values) { return Median(std::move(values)).value_or(0); }

std::string Format(const char* format, double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

// The ground-truth pose of each frame, by frame key.
std::unordered_map<std::uint64_t, const Pose*> IndexTruth(const std::vector<PoseRecord>& truth) {
  std::unordered_map<std::uint64_t, const Pose*> index;
  index.reserve(truth.size());
  for (const PoseRecord& record : truth) index.emplace(record.frame.Key(), &record.world_from_cam);
  return index;
}

bool InvertsOnReading(PoseConvention convention) {
  return convention != PoseConvention::kCameraToWorld;
}

// The rotation (camera-to-world) the line would have given had its four quaternion columns been
// read as `qx qy qz qw`.
Eigen::Quaterniond ReorderedRotation(const Pose& parsed, PoseConvention convention) {
  const bool inverts = InvertsOnReading(convention);
  const Eigen::Quaterniond as_written = inverts ? parsed.rotation.conjugate() : parsed.rotation;
  // Columns 1-4 were read as w x y z; as x y z w they give w = column 4, x = column 1, ...
  const Eigen::Quaterniond reordered(as_written.z(), as_written.w(), as_written.x(),
                                     as_written.y());
  return inverts ? reordered.conjugate() : reordered;
}

std::string InvertedHint(PoseConvention convention) {
  switch (convention) {
    case PoseConvention::kCameraToWorld:
      return "the poses look world-to-camera: pass --convention world-to-camera (to eval and "
             "submit; as an upload, the field convention=world-to-camera), or write "
             "camera-to-world poses: t is the camera centre";
    case PoseConvention::kWorldToCamera:
      return "the poses look camera-to-world already: drop --convention world-to-camera";
    case PoseConvention::kKapture:
      return "kapture trajectories are world-to-camera, but these poses look camera-to-world: "
             "write them in the RIO10 format (camera-to-world) instead";
  }
  return "";
}

std::string Frames(std::size_t frames) { return std::to_string(frames) + " frames"; }

}  // namespace

InversionCheck CheckInversion(const std::vector<PoseRecord>& records,
                              const std::vector<PoseRecord>& ground_truth,
                              const ConventionCheckOptions& options) {
  const auto truth = IndexTruth(ground_truth);
  std::vector<double> as_given;
  std::vector<double> inverted;
  for (const PoseRecord& record : records) {
    const auto it = truth.find(record.frame.Key());
    if (it == truth.end()) continue;
    const Eigen::Vector3d& centre = it->second->translation;
    as_given.push_back((record.world_from_cam.translation - centre).norm());
    inverted.push_back((record.world_from_cam.Inverse().translation - centre).norm());
  }
  InversionCheck check;
  check.frames = as_given.size();
  check.median_dt_m_as_given = MedianOrZero(std::move(as_given));
  check.median_dt_m_inverted = MedianOrZero(std::move(inverted));
  check.looks_inverted =
      check.frames >= options.min_frames && check.median_dt_m_as_given >= options.min_median_dt_m &&
      check.median_dt_m_inverted < options.inverted_ratio * check.median_dt_m_as_given;
  return check;
}

QuaternionOrderCheck CheckQuaternionOrder(const std::vector<PoseRecord>& records,
                                          const std::vector<PoseRecord>& ground_truth,
                                          PoseConvention convention,
                                          const ConventionCheckOptions& options) {
  const auto truth = IndexTruth(ground_truth);
  std::vector<double> as_read;
  std::vector<double> reordered;
  QuaternionOrderCheck check;
  for (const PoseRecord& record : records) {
    const auto it = truth.find(record.frame.Key());
    if (it == truth.end()) continue;
    const Eigen::Quaterniond& truth_rotation = it->second->rotation;
    as_read.push_back(RotationErrorDeg(truth_rotation, record.world_from_cam.rotation));
    reordered.push_back(
        RotationErrorDeg(truth_rotation, ReorderedRotation(record.world_from_cam, convention)));
    if (reordered.back() < as_read.back()) ++check.frames_better_reordered;
  }
  check.frames = as_read.size();
  check.median_dr_deg_as_read = MedianOrZero(std::move(as_read));
  check.median_dr_deg_reordered = MedianOrZero(std::move(reordered));
  check.looks_xyzw =
      check.frames >= options.min_frames &&
      check.median_dr_deg_as_read >= options.min_median_dr_deg &&
      check.median_dr_deg_reordered < options.reordered_ratio * check.median_dr_deg_as_read &&
      2 * check.frames_better_reordered > check.frames;
  return check;
}

ConventionChecks RunConventionChecks(const std::vector<PoseRecord>& records,
                                     const std::vector<PoseRecord>& ground_truth,
                                     PoseConvention convention,
                                     const ConventionCheckOptions& options) {
  return {CheckInversion(records, ground_truth, options),
          CheckQuaternionOrder(records, ground_truth, convention, options)};
}

std::vector<ConventionWarning> ConventionWarnings(const ConventionChecks& checks,
                                                  PoseConvention convention,
                                                  bool withhold_numbers) {
  std::vector<ConventionWarning> warnings;
  const std::string read_as = " (" + std::string(PoseConventionName(convention)) + ")";
  if (checks.inversion.looks_inverted) {
    const InversionCheck& c = checks.inversion;
    warnings.push_back(
        {"inverted-poses",
         withhold_numbers ? "the poses look inverted: inverting every pose brings them far closer "
                            "to the ground truth than as read" +
                                read_as
                          : "the poses look inverted: median translation error " +
                                Format("%.3f m", c.median_dt_m_as_given) + " as read" + read_as +
                                ", " + Format("%.3f m", c.median_dt_m_inverted) +
                                " with every pose inverted (" + Frames(c.frames) + ")",
         InvertedHint(convention)});
  }
  if (checks.quaternion_order.looks_xyzw) {
    const QuaternionOrderCheck& c = checks.quaternion_order;
    warnings.push_back(
        {"quaternion-order",
         withhold_numbers
             ? std::string("the quaternions look written as qx qy qz qw: read in that order "
                           "they are far closer to the ground-truth rotations than as qw qx qy qz")
             : "the quaternions look written as qx qy qz qw: median rotation error " +
                   Format("%.1f deg", c.median_dr_deg_as_read) + " read as qw qx qy qz, " +
                   Format("%.1f deg", c.median_dr_deg_reordered) +
                   " read as qx qy qz qw (lower on " + std::to_string(c.frames_better_reordered) +
                   " of " + Frames(c.frames) + ")",
         "write the columns as `frame_id qw qx qy qz tx ty tz`, the scalar w first (scipy: "
         "Rotation.as_quat(scalar_first=True), or move the last of the four columns first; "
         "Eigen: q.w(), q.x(), q.y(), q.z(), not q.coeffs())"});
  }
  return warnings;
}

}  // namespace rio10
