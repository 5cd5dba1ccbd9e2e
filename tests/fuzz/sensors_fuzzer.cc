// libFuzzer target: the IMU readers — Total Capture .sensors, its calibration files and the
// quaternion CSV table — on the same bytes, then the limb directions of what reads.

#include "io/imu_import.h"
#include "io/skeleton_io.h"
#include "tests/fuzz/importer_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const orpose::Skeleton* skeleton =
      new orpose::Skeleton(*orpose::LoadSkeletonPreset("totalcapture16"));
  const std::string sensors = orpose::fuzz::WriteInput("sensors", "s.sensors", data, size);
  absl::StatusOr<orpose::SensorReadings> readings = orpose::ReadTotalCaptureSensors(sensors);
  const std::string calib = orpose::fuzz::WriteInput("sensors", "calib_imu_ref.txt", data, size);
  absl::StatusOr<std::map<std::string, Eigen::Quaterniond>> ref =
      orpose::ReadTotalCaptureImuCalibration(calib);
  const std::string table = orpose::fuzz::WriteInput("sensors", "q.csv", data, size);
  (void)orpose::ReadQuaternionTable(table, *skeleton);
  if (readings.ok()) {
    absl::StatusOr<std::vector<int>> limbs = orpose::SensorOfEachLimb(*readings, *skeleton, "");
    if (limbs.ok()) {
      absl::StatusOr<std::vector<std::vector<Eigen::Quaterniond>>> bones = orpose::BoneOrientations(
          *readings, *limbs, ref.ok() ? *ref : std::map<std::string, Eigen::Quaterniond>(), {}, "");
      if (bones.ok()) {
        (void)orpose::LimbDirections(*bones, std::vector<Eigen::Vector3d>(
                                                 skeleton->num_imu_limbs(), Eigen::Vector3d::UnitY()));
      }
    }
  }
  return 0;
}
