// Unit dual quaternions of rigid camera poses and their equal-weight linear blend (DLB,
// Kavan et al., "Skinning with Dual Quaternions", I3D 2007), used by the sequence refinement
// of docs/METRICS.md#sequences.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "metrics/camera.h"

namespace rio10 {

// real = the rotation q, dual = 0.5 * (0, t) * q; the pose is camera-to-world
// (point_in_world = q * point_in_cam + t).
struct DualQuaternion {
  Eigen::Quaterniond real = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond dual = Eigen::Quaterniond(0, 0, 0, 0);

  static DualQuaternion FromPose(const Pose& pose);
  // real normalised to unit length first (dual scaled alike); t = 2 * vec(dual * conj(real)).
  Pose ToPose() const;
};

// The equal-weight DLB of `poses` (at least one): every dual quaternion gets weight 1/n, the
// sum is normalised by the norm of its real part. q and -q are the same rotation, so each
// pose's sign is first aligned to the first pose (its real part flipped, with its dual part,
// when its dot product with the first pose's rotation is negative); without it two nearly
// equal rotations of opposite signs would cancel. Two poses rotated by +a and -a about one
// axis blend to the rotation in the middle; poses of equal rotation blend to the mean
// translation.
Pose BlendPoses(const std::vector<Pose>& poses);

}  // namespace rio10
