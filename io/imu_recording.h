#ifndef ORPOSE_IO_IMU_RECORDING_H_
#define ORPOSE_IO_IMU_RECORDING_H_

// Recorded IMU streams: limb directions from a .npy array, and Total Capture's Xsens sensor
// orientations with their calibration files.

#include <map>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "absl/status/statusor.h"
#include "core/imu.h"

namespace orpose {

// A .npy file (format 1.0–3.0, little-endian float32 or float64, C order) of shape
// [F, num_limbs, 3]: per frame the unit world direction of each IMU limb. A row with a NaN, or
// all zero, is a missing reading; any other row must have a norm within 1 ± 0.01 (it is
// normalised). Errors name the file and, for a bad row, the frame and the limb.
absl::StatusOr<std::vector<ImuDirections>> ReadImuDirectionsNpy(const std::string& path,
                                                                int num_limbs);

// A Total Capture `*_Xsens.sensors` (or `*_Xsens_AuxFields.sensors`) file: a line
// "<sensors> <frames>", then per frame a line with the frame number followed by one line per
// sensor: "<name> w x y z" and its other fields (acceleration, ...), ignored. The quaternion
// is the sensor's orientation in its inertial frame (inertial_from_sensor).
struct TotalCaptureSensors {
  std::vector<std::string> names;                           // in the file's order
  std::vector<std::vector<Eigen::Quaterniond>> frames;      // [frame][sensor]
};
absl::StatusOr<TotalCaptureSensors> ReadTotalCaptureSensors(const std::string& path);

// A Total Capture calibration file (`*_calib_imu_ref.txt`: world_from_inertial per sensor,
// `*_calib_imu_bone.txt`: bone_from_sensor): a line with the number of sensors, then one line
// per sensor "<name> x y z w" (the quaternion in x y z w order).
absl::StatusOr<std::map<std::string, Eigen::Quaterniond>> ReadTotalCaptureCalibration(
    const std::string& path);

// The limb directions of every frame of a Total Capture recording: limb b from the sensor
// named sensor_of_limb[b], with its two calibrations and `limb_axis_in_bone`
// (LimbDirectionFromSensor, core/imu.h). NotFound naming the file when a sensor is absent.
absl::StatusOr<std::vector<ImuDirections>> ReadTotalCaptureDirections(
    const std::string& sensors_path, const std::string& calib_ref_path,
    const std::string& calib_bone_path, const std::vector<std::string>& sensor_of_limb,
    const Eigen::Vector3d& limb_axis_in_bone);

}  // namespace orpose

#endif  // ORPOSE_IO_IMU_RECORDING_H_
