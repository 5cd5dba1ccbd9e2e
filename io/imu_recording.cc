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
#include "io/numpy_array.h"

namespace orpose {
namespace {

// Splits a line at spaces and tabs.
std::vector<std::string> Fields(const std::string& line) {
  return absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
}

absl::Status LineError(const std::string& path, int line, const std::string& message) {
  return absl::InvalidArgumentError(absl::StrCat(path, ":", line, ": ", message));
}

absl::StatusOr<std::vector<double>> Numbers(const std::string& path, int line,
                                            const std::vector<std::string>& fields, size_t first) {
  std::vector<double> values;
  for (size_t i = first; i < fields.size(); ++i) {
    double value = 0.0;
    if (!absl::SimpleAtod(fields[i], &value)) {
      return LineError(path, line, absl::StrCat("expected a number, found '", fields[i], "'"));
    }
    values.push_back(value);
  }
  return values;
}

}  // namespace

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

absl::StatusOr<TotalCaptureSensors> ReadTotalCaptureSensors(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::string line;
  int line_number = 1;
  int64_t num_sensors = 0, num_frames = 0;
  if (!std::getline(in, line)) return LineError(path, 1, "empty file");
  const std::vector<std::string> head = Fields(line);
  if (head.size() != 2 || !absl::SimpleAtoi(head[0], &num_sensors) ||
      !absl::SimpleAtoi(head[1], &num_frames) || num_sensors <= 0 || num_frames < 0) {
    return LineError(path, 1, absl::StrCat("expected '<sensors> <frames>', found '", line, "'"));
  }
  TotalCaptureSensors out;
  for (int64_t f = 0; f < num_frames; ++f) {
    ++line_number;
    int64_t frame_number = 0;
    if (!std::getline(in, line)) {
      return LineError(path, line_number, absl::StrCat("file ends after ", f, " of ", num_frames,
                                                       " frames"));
    }
    const std::vector<std::string> frame_fields = Fields(line);
    if (frame_fields.size() != 1 || !absl::SimpleAtoi(frame_fields[0], &frame_number)) {
      return LineError(path, line_number,
                       absl::StrCat("expected the frame number, found '", line, "'"));
    }
    std::vector<Eigen::Quaterniond> frame;
    for (int64_t s = 0; s < num_sensors; ++s) {
      ++line_number;
      if (!std::getline(in, line)) {
        return LineError(path, line_number, absl::StrCat("file ends in frame ", frame_number));
      }
      const std::vector<std::string> fields = Fields(line);
      if (fields.size() < 5) {
        return LineError(path, line_number,
                         absl::StrCat("expected '<sensor> w x y z ...', found '", line, "'"));
      }
      if (f == 0) {
        out.names.push_back(fields[0]);
      } else if (fields[0] != out.names[s]) {
        return LineError(path, line_number, absl::StrCat("expected sensor '", out.names[s],
                                                         "' (the first frame's order), found '",
                                                         fields[0], "'"));
      }
      std::vector<std::string> quaternion(fields.begin(), fields.begin() + 5);
      absl::StatusOr<std::vector<double>> q = Numbers(path, line_number, quaternion, 1);
      if (!q.ok()) return q.status();
      frame.push_back(Eigen::Quaterniond((*q)[0], (*q)[1], (*q)[2], (*q)[3]));
    }
    out.frames.push_back(std::move(frame));
  }
  return out;
}

absl::StatusOr<std::map<std::string, Eigen::Quaterniond>> ReadTotalCaptureCalibration(
    const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::string line;
  int64_t count = 0;
  if (!std::getline(in, line) || Fields(line).size() != 1 ||
      !absl::SimpleAtoi(Fields(line)[0], &count) || count <= 0) {
    return LineError(path, 1, "expected the number of sensors");
  }
  std::map<std::string, Eigen::Quaterniond> out;
  for (int64_t s = 0; s < count; ++s) {
    const int line_number = static_cast<int>(s) + 2;
    if (!std::getline(in, line)) {
      return LineError(path, line_number, absl::StrCat("file ends after ", s, " of ", count,
                                                       " sensors"));
    }
    const std::vector<std::string> fields = Fields(line);
    if (fields.size() != 5) {
      return LineError(path, line_number,
                       absl::StrCat("expected '<sensor> x y z w', found '", line, "'"));
    }
    absl::StatusOr<std::vector<double>> q = Numbers(path, line_number, fields, 1);
    if (!q.ok()) return q.status();
    if (out.count(fields[0]) > 0) {
      return LineError(path, line_number, absl::StrCat("duplicate sensor '", fields[0], "'"));
    }
    out[fields[0]] = Eigen::Quaterniond((*q)[3], (*q)[0], (*q)[1], (*q)[2]);
  }
  return out;
}

absl::StatusOr<std::vector<ImuDirections>> ReadTotalCaptureDirections(
    const std::string& sensors_path, const std::string& calib_ref_path,
    const std::string& calib_bone_path, const std::vector<std::string>& sensor_of_limb,
    const Eigen::Vector3d& limb_axis_in_bone) {
  absl::StatusOr<TotalCaptureSensors> sensors = ReadTotalCaptureSensors(sensors_path);
  if (!sensors.ok()) return sensors.status();
  absl::StatusOr<std::map<std::string, Eigen::Quaterniond>> ref =
      ReadTotalCaptureCalibration(calib_ref_path);
  if (!ref.ok()) return ref.status();
  absl::StatusOr<std::map<std::string, Eigen::Quaterniond>> bone =
      ReadTotalCaptureCalibration(calib_bone_path);
  if (!bone.ok()) return bone.status();
  std::vector<int> index;
  std::vector<ImuCalibration> calibration;
  for (const std::string& name : sensor_of_limb) {
    const auto it = std::find(sensors->names.begin(), sensors->names.end(), name);
    if (it == sensors->names.end()) {
      return absl::NotFoundError(absl::StrCat(sensors_path, ": no sensor '", name, "'; it has ",
                                              absl::StrJoin(sensors->names, ", ")));
    }
    for (const auto& [file, table] : {std::pair{&calib_ref_path, &*ref},
                                      std::pair{&calib_bone_path, &*bone}}) {
      if (table->count(name) == 0) {
        return absl::NotFoundError(absl::StrCat(*file, ": no calibration of sensor '", name, "'"));
      }
    }
    index.push_back(static_cast<int>(it - sensors->names.begin()));
    calibration.push_back({ref->at(name), bone->at(name), limb_axis_in_bone});
  }
  std::vector<ImuDirections> frames;
  for (const std::vector<Eigen::Quaterniond>& frame : sensors->frames) {
    ImuDirections directions(3, static_cast<int>(index.size()));
    for (size_t b = 0; b < index.size(); ++b) {
      directions.col(b) = LimbDirectionFromSensor(frame[index[b]], calibration[b]);
    }
    frames.push_back(std::move(directions));
  }
  return frames;
}

}  // namespace orpose
