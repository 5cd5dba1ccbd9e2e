#ifndef ORPOSE_CORE_IMU_H_
#define ORPOSE_CORE_IMU_H_

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "core/skeleton.h"

namespace orpose {

// IMU readings of one frame: a 3 × B matrix whose column b is the unit direction, in the
// world frame, of IMU limb b (child − parent). A missing reading is a column of NaN and
// simply drops the terms that use it.
using ImuDirections = Eigen::Matrix3Xd;

bool IsMissing(const Eigen::Vector3d& direction);  // any component NaN

// The exact directions of every IMU limb of a pose (3 × J, mm); NaN for a zero-length limb.
ImuDirections ImuDirectionsFromPose(const Skeleton& skeleton, const Eigen::Matrix3Xd& joints);

// The TotalCapture calibration of one sensor: the sensor's orientation is reported in its
// inertial frame; world_from_inertial (the "reference" calibration) and bone_from_sensor
// (the sensor's mounting on the bone) turn it into the bone's orientation:
//   world_from_bone = world_from_inertial · inertial_from_sensor · bone_from_sensor⁻¹,
// and the limb direction is world_from_bone · limb_axis_in_bone.
struct ImuCalibration {
  Eigen::Quaterniond world_from_inertial = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond bone_from_sensor = Eigen::Quaterniond::Identity();
  Eigen::Vector3d limb_axis_in_bone = Eigen::Vector3d::UnitX();  // unit
};

Eigen::Vector3d LimbDirectionFromSensor(const Eigen::Quaterniond& inertial_from_sensor,
                                        const ImuCalibration& calibration);

}  // namespace orpose

#endif  // ORPOSE_CORE_IMU_H_
