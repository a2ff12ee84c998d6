#include "metrics/object_pose_error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace rio10 {
namespace {

double RadToDeg(double rad) { return rad * 180.0 / std::numbers::pi; }

double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a x b| and a.b stays accurate for tiny and near-180 degree angles.
  return RadToDeg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

}  // namespace

double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Quaterniond qa(a);
  const Eigen::Quaterniond qb(b);
  const double dot = std::min(1.0, std::abs(qa.normalized().dot(qb.normalized())));
  return RadToDeg(2.0 * std::acos(dot));
}

double SymmetricRotationErrorDeg(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& truth,
                                 ObjectSymmetry symmetry) {
  const int folds = ObjectSymmetryFoldCount(symmetry);
  if (folds == 0) {
    // min over theta of angle(predicted^-1 truth Rz(theta)) is the angle between the up axes.
    return AngleBetweenDeg(predicted.col(2), truth.col(2));
  }
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < folds; ++k) {
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(2.0 * std::numbers::pi * k / folds, Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    best = std::min(best, RotationAngleDeg(predicted, truth * turn));
  }
  return best;
}

ObjectPoseError SymmetryAwareObjectError(const Eigen::Matrix4d& predicted,
                                         std::span<const Eigen::Matrix4d> valid_truths,
                                         const Eigen::Vector3d& centre_in_reference,
                                         ObjectSymmetry symmetry,
                                         const ObjectPoseErrorOptions& options) {
  if (valid_truths.empty()) throw std::invalid_argument("SymmetryAwareObjectError: no truth");
  const Eigen::Vector3d predicted_centre =
      predicted.topLeftCorner<3, 3>() * centre_in_reference + predicted.topRightCorner<3, 1>();
  ObjectPoseError best;
  double best_score = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < valid_truths.size(); ++i) {
    const Eigen::Matrix4d& truth = valid_truths[i];
    const Eigen::Vector3d true_centre =
        truth.topLeftCorner<3, 3>() * centre_in_reference + truth.topRightCorner<3, 1>();
    ObjectPoseError error;
    error.translation_m = (predicted_centre - true_centre).norm();
    error.rotation_deg = SymmetricRotationErrorDeg(predicted.topLeftCorner<3, 3>(),
                                                   truth.topLeftCorner<3, 3>(), symmetry);
    error.truth_index = static_cast<int>(i);
    const double score = std::max(error.translation_m / options.translation_scale_m,
                                  error.rotation_deg / options.rotation_scale_deg);
    if (score < best_score) {
      best_score = score;
      best = error;
    }
  }
  return best;
}

}  // namespace rio10
