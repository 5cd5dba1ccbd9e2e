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

// The limb directions of every frame of a Total Capture recording: limb b from the sensor
// named sensor_of_limb[b], with its two calibrations and `limb_axis_in_bone`
// (LimbDirectionFromSensor, core/imu.h); the files are read by io/imu_import.h. NotFound naming the file when a sensor is absent.
absl::StatusOr<std::vector<ImuDirections>> ReadTotalCaptureDirections(
    const std::string& sensors_path, const std::string& calib_ref_path,
    const std::string& calib_bone_path, const std::vector<std::string>& sensor_of_limb,
    const Eigen::Vector3d& limb_axis_in_bone);

}  // namespace orpose

#endif  // ORPOSE_IO_IMU_RECORDING_H_
