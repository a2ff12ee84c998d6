// Translation and rotation error of a camera pose estimate (docs/METRICS.md).
#pragma once

#include <Eigen/Geometry>

#include "metrics/camera.h"

namespace rio10 {

// dt = ||t^ - t||_2 in metres: distance between the camera centres.
double TranslationErrorM(const Pose& truth, const Pose& estimate);

// dr = 2 * acos(|<q, q^>|) in degrees, in [0, 180]: the angle of the relative rotation.
// Both quaternions are normalised first. Computed as 2 * atan2(||vec(q^-1 q^)||, |w(q^-1 q^)|),
// which equals the acos form but stays accurate near 0 (acos loses half the digits there).
double RotationErrorDeg(const Eigen::Quaterniond& truth, const Eigen::Quaterniond& estimate);

struct PoseError {
  double dt_m = 0;
  double dr_deg = 0;
};
PoseError ComputePoseError(const Pose& truth, const Pose& estimate);

}  // namespace rio10
