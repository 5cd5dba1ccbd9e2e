#include "io/imu_recording.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/status_macros.h"
#include "io/imu_import.h"
#include "io/numpy_array.h"

namespace orpose {

absl::StatusOr<std::vector<ImuDirections>> ReadImuDirectionsNpy(const std::string& path,
                                                                int num_limbs) {
  absl::StatusOr<NumpyArray> read = ReadNumpyArray(path, "");
  if (!read.ok()) return read.status();
  const std::vector<int64_t>& shape = read->shape;
  if (shape.size() != 3 || shape[1] != num_limbs || shape[2] != 3) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": shape: expected (F, ", num_limbs, ", 3) (frames, IMU limbs, xyz), ",
                     "found (", absl::StrJoin(shape, ", "), ")"));
  }
  const std::vector<double>& values = read->values;
  std::vector<ImuDirections> frames(shape[0], ImuDirections(3, num_limbs));
  for (int64_t f = 0; f < shape[0]; ++f) {
    for (int b = 0; b < num_limbs; ++b) {
      const double* v = &values[(f * num_limbs + b) * 3];
      Eigen::Vector3d direction(v[0], v[1], v[2]);
      const double norm = direction.norm();
      if (direction.hasNaN() || norm == 0.0) {
        direction.setConstant(std::numeric_limits<double>::quiet_NaN());
      } else if (!(std::abs(norm - 1.0) <= 0.01)) {
        return absl::InvalidArgumentError(absl::StrCat(
            path, ": frame ", f, ", limb ", b, ": expected a unit direction, found norm ", norm));
      } else {
        direction /= norm;
      }
      frames[f].col(b) = direction;
    }
  }
  return frames;
}

absl::StatusOr<std::vector<ImuDirections>> ReadTotalCaptureDirections(
    const std::string& sensors_path, const std::string& calib_ref_path,
    const std::string& calib_bone_path, const std::vector<std::string>& sensor_of_limb,
    const Eigen::Vector3d& limb_axis_in_bone) {
  ORPOSE_ASSIGN_OR_RETURN(const SensorReadings sensors, ReadTotalCaptureSensors(sensors_path));
  ORPOSE_ASSIGN_OR_RETURN(const auto ref, ReadTotalCaptureImuCalibration(calib_ref_path));
  ORPOSE_ASSIGN_OR_RETURN(const auto bone, ReadTotalCaptureImuCalibration(calib_bone_path));
  std::vector<int> index;
  std::vector<ImuCalibration> calibration;
  for (const std::string& name : sensor_of_limb) {
    const auto it = std::find(sensors.names.begin(), sensors.names.end(), name);
    if (it == sensors.names.end()) {
      return absl::NotFoundError(absl::StrCat(sensors_path, ": no sensor '", name, "'; it has ",
                                              absl::StrJoin(sensors.names, ", ")));
    }
    for (const auto& [file, table] : {std::pair{&calib_ref_path, &ref},
                                      std::pair{&calib_bone_path, &bone}}) {
      if (table->count(name) == 0) {
        return absl::NotFoundError(absl::StrCat(*file, ": no calibration of sensor '", name, "'"));
      }
    }
    index.push_back(static_cast<int>(it - sensors.names.begin()));
    calibration.push_back({ref.at(name), bone.at(name), limb_axis_in_bone});
  }
  std::vector<ImuDirections> frames;
  for (const std::vector<Eigen::Quaterniond>& frame : sensors.frames) {
    ImuDirections directions(3, static_cast<int>(index.size()));
    for (size_t b = 0; b < index.size(); ++b) {
      directions.col(b) = LimbDirectionFromSensor(frame[index[b]], calibration[b]);
    }
    frames.push_back(std::move(directions));
  }
  return frames;
}

}  // namespace orpose
