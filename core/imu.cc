#include "core/imu.h"

#include <cmath>
#include <limits>

namespace orpose {

bool IsMissing(const Eigen::Vector3d& direction) { return direction.hasNaN(); }

ImuDirections ImuDirectionsFromPose(const Skeleton& skeleton, const Eigen::Matrix3Xd& joints) {
  ImuDirections directions(3, skeleton.num_imu_limbs());
  for (int b = 0; b < skeleton.num_imu_limbs(); ++b) {
    const Bone& limb = skeleton.imu_limbs[b];
    const Eigen::Vector3d limb_vector = joints.col(limb.child) - joints.col(limb.parent);
    const double length = limb_vector.norm();
    if (std::isfinite(length) && length > 1e-9) {
      directions.col(b) = limb_vector / length;
    } else {
      directions.col(b).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  return directions;
}

Eigen::Vector3d LimbDirectionFromSensor(const Eigen::Quaterniond& inertial_from_sensor,
                                        const ImuCalibration& calibration) {
  const Eigen::Vector3d missing = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const double norm = inertial_from_sensor.norm();
  if (!inertial_from_sensor.coeffs().allFinite() || !(norm > 1e-9)) return missing;
  // world_from_bone = world_from_inertial · inertial_from_sensor · bone_from_sensor⁻¹.
  const Eigen::Quaterniond world_from_bone = calibration.world_from_inertial.normalized() *
                                             inertial_from_sensor.normalized() *
                                             calibration.bone_from_sensor.normalized().conjugate();
  const Eigen::Vector3d direction = world_from_bone * calibration.limb_axis_in_bone.normalized();
  if (!direction.allFinite()) return missing;
  return direction.normalized();
}

}  // namespace orpose
