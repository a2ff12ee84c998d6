// Symmetry- and ambiguity-aware error of one predicted object transform
// (docs/METRICS.md#object-re-localization, thesis Sec. 9.4, eq. 9.6-9.7). Pure: std and Eigen only.
//
// Transforms are rigid 4x4 matrices acting on points in reference-scan coordinates (metres),
// `rescan_from_reference` in the sense of 3RScan.json's rigid changes: they move the instance
// from where it is in the reference scan to where it is in the re-scan.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>

#include "metrics/object_symmetry.h"

namespace rio10 {

// Geodesic angle between two rotations, degrees in [0, 180] (2 acos |<q_a, q_b>|).
double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Rotation error between a predicted and a true rotation, minimised over the symmetric
// equivalents of the object: truth * Rz(360 k / n deg) for the n-fold symmetries, and for the
// rotational symmetry the angle between the two images of the up axis (+Z) alone.
double SymmetricRotationErrorDeg(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& truth,
                                 ObjectSymmetry symmetry);

struct ObjectPoseError {
  double rotation_deg = 0;   // symmetry-aware rotation error of the chosen valid truth
  double translation_m = 0;  // |predicted * centre - truth * centre|, metres
  int truth_index = 0;       // which of the valid truths was chosen (0 = the instance itself)
};

// How the best valid truth is chosen when there are several (look-alikes): the one with the
// smallest max(translation_m / translation_scale_m, rotation_deg / rotation_scale_deg). With
// the scales of the tightest recall threshold and thresholds proportional to it (0.1 m,
// 10 deg and 0.2 m, 20 deg), a prediction is within a threshold iff some valid truth is.
struct ObjectPoseErrorOptions {
  double translation_scale_m = 0.1;
  double rotation_scale_deg = 10.0;
};

// Error of `predicted` against the valid truths of one instance: valid_truths[0] is the
// instance's own annotated transform, the others are the transforms that would also be right
// (a look-alike's truth composed with the alignment of this instance onto it). The symmetry is
// the instance's; rotations about +Z through `centre_in_reference` leave the centre in place,
// so symmetry changes only the rotation error. valid_truths must not be empty.
ObjectPoseError SymmetryAwareObjectError(const Eigen::Matrix4d& predicted,
                                         std::span<const Eigen::Matrix4d> valid_truths,
                                         const Eigen::Vector3d& centre_in_reference,
                                         ObjectSymmetry symmetry,
                                         const ObjectPoseErrorOptions& options = {});

}  // namespace rio10
