#ifndef ORPOSE_SIM_IMU_MODEL_H_
#define ORPOSE_SIM_IMU_MODEL_H_

#include <random>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "core/imu.h"
#include "core/skeleton.h"
#include "io/config.h"
#include "yaml-cpp/yaml.h"

namespace orpose::sim {

// Simulated IMU limb directions. For sensor b with true direction d (child − parent, unit):
//   d̂ = R_z(ψ_b(t)) · R_white(t) · M_b(d)
// where M_b(d) tilts d by a fixed angle θ_b (uniform in [misalignment_min_deg,
// misalignment_max_deg]) towards a fixed azimuth φ_b of a limb frame (x = d, y = the subject's
// left axis from the hips made orthogonal to d, z = x × y), so the error turns with the limb
// as a mounting error does and is θ_b whatever the pose; ψ_b a heading drift about world Z following an
// Ornstein–Uhlenbeck walk, dψ = −ψ/τ dt + σ_d dW (τ = heading_reversion_s; τ = 0 is a pure
// random walk from 0), started from its stationary law σ_d √(τ/2) and reset per sequence;
// R_white a per-frame turn with N(0, white_noise_deg²) per axis. `ideal`: d̂ = d.
struct ImuNoiseOptions {
  bool ideal = false;
  double misalignment_min_deg = 2.5;          // degrees
  double misalignment_max_deg = 6.0;          // degrees
  double heading_drift_deg_per_sqrt_s = 0.8;  // σ_d, degrees / √s
  double heading_reversion_s = 20.0;          // τ, seconds (0: pure random walk)
  double white_noise_deg = 1.0;               // per axis, degrees
};

absl::Status ParseImuNoiseOptions(const ConfigNode& node, ImuNoiseOptions* options);
YAML::Node ImuNoiseOptionsToYaml(const ImuNoiseOptions& options);

// One rig of sensors: the fixed misalignments are drawn once (per dataset).
class ImuNoiseModel {
 public:
  ImuNoiseModel(const Skeleton& skeleton, const ImuNoiseOptions& options, std::mt19937_64* rng);

  // Directions of every frame of one sequence (frames `dt_s` seconds apart); a fresh drift.
  std::vector<ImuDirections> SimulateSequence(const std::vector<Eigen::Matrix3Xd>& poses,
                                              double dt_s, std::mt19937_64* rng) const;

 private:
  const Skeleton& skeleton_;
  const ImuNoiseOptions options_;
  // The fixed misalignment of sensor `sensor` applied to direction d.
  Eigen::Vector3d Misaligned(int sensor, const Eigen::Vector3d& d,
                             const Eigen::Matrix3d& heading) const;

  std::vector<double> tilt_rad_, tilt_azimuth_rad_;  // per sensor
};

// Angle (degrees) between two unit directions; NaN when either is missing.
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace orpose::sim

#endif  // ORPOSE_SIM_IMU_MODEL_H_
