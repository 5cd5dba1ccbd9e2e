#ifndef ORPOSE_SIM_IMU_MODEL_H_
#define ORPOSE_SIM_IMU_MODEL_H_

#include <cstdint>
#include <iosfwd>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "core/imu.h"
#include "core/skeleton.h"
#include "io/config.h"
#include "yaml-cpp/yaml.h"

namespace orpose::sim {

// Per-sensor values of the noise model (ImuNoiseOptions), each replacing the global one for
// that sensor when set; what `orpose synth --fit_imu` writes.
struct SensorNoiseOptions {
  std::optional<double> misalignment_deg;          // θ_b, degrees (instead of the uniform draw)
  std::optional<double> misalignment_azimuth_deg;  // φ_b, degrees (instead of the uniform draw)
  std::optional<double> heading_drift_deg_per_sqrt_s;  // σ_d, degrees / √s
  std::optional<double> heading_reversion_s;           // τ, seconds
  std::optional<double> white_noise_deg;               // per axis, degrees
  // ν of a Student-t white noise (the per-axis turn σ·n·√(ν / χ²_ν), one χ² per frame);
  // 0 = Gaussian (the default). Heavy tails, as real sensors' outliers.
  std::optional<double> white_noise_dof;
};

// A recorded IMU stream of one motion source (`imu.mode: file`).
//   format npy: `path` is a .npy [F, B, 3] (float32 or float64, C order) of unit world
//     directions (child − parent) in the skeleton's IMU-limb order; NaN = missing;
//   format totalcapture: `path` is a Total Capture `*_Xsens.sensors` file, `calib_ref` and
//     `calib_bone` its `*_calib_imu_ref.txt` / `*_calib_imu_bone.txt`, `sensors` names the
//     sensor of each IMU limb (e.g. rkne-rank: R_LowLeg) and `limb_axis_in_bone` the limb's
//     axis in the bone frame (core/imu.h LimbDirectionFromSensor).
// Frames: with rows `source` (default) row r holds the clip's source frame r (the recording
// runs at the mocap's rate and starts with it), with `generated` one row per generated frame
// of the sequence; `row_offset` is added to the row in both.
struct ImuRecordingSource {
  std::string sequence;  // the motion source's (sequence's) name
  std::string format = "npy";
  std::string path, calib_ref, calib_bone;  // as written in the config
  std::map<std::string, std::string> sensors;
  Eigen::Vector3d limb_axis_in_bone = Eigen::Vector3d::UnitX();
  std::string rows = "source";
  int row_offset = 0;
};

// Simulated IMU limb directions. For sensor b with true direction d (child − parent, unit):
//   d̂ = R_z(ψ_b(t)) · R_white(t) · M_b(d)
// where M_b(d) tilts d by a fixed angle θ_b (uniform in [misalignment_min_deg,
// misalignment_max_deg]) towards a fixed azimuth φ_b of a limb frame (x = d, y = the subject's
// left axis from the hips made orthogonal to d, z = x × y), so the error turns with the limb
// as a mounting error does and is θ_b whatever the pose; ψ_b a heading drift about world Z following an
// Ornstein–Uhlenbeck walk, dψ = −ψ/τ dt + σ_d dW (τ = heading_reversion_s; τ = 0 is a pure
// random walk from 0), started from its stationary law σ_d √(τ/2) and reset per sequence;
// R_white a per-frame turn with N(0, white_noise_deg²) per axis. `ideal`: d̂ = d. `file`:
// the directions are read from recordings (`files`), one per test source, not simulated.
struct ImuNoiseOptions {
  enum class Mode { kNoisy, kIdeal, kFile };
  Mode mode = Mode::kNoisy;
  double misalignment_min_deg = 2.5;          // degrees
  double misalignment_max_deg = 6.0;          // degrees
  double heading_drift_deg_per_sqrt_s = 0.8;  // σ_d, degrees / √s
  double heading_reversion_s = 20.0;          // τ, seconds (0: pure random walk)
  double white_noise_deg = 1.0;               // per axis, degrees
  std::map<std::string, SensorNoiseOptions> sensors;  // by IMU limb name ("rkne-rank")
  std::vector<ImuRecordingSource> files;              // mode file
};

// Strict reader of the `imu:` mapping; `limb_names` are the skeleton's IMU limbs
// ("parent-child"), the keys allowed under `sensors` and in a recording's `sensors`.
absl::Status ParseImuNoiseOptions(const ConfigNode& node,
                                  const std::vector<std::string>& limb_names,
                                  ImuNoiseOptions* options);
YAML::Node ImuNoiseOptionsToYaml(const ImuNoiseOptions& options);

// One rig of sensors: the fixed misalignments are drawn once (per dataset).
class ImuNoiseModel {
 public:
  // Per-sensor values (options.sensors) are looked up by limb name, "parent-child".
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

  // Per sensor: θ_b, φ_b, σ_d (rad / √s), τ (s), white σ (rad), white ν (0: Gaussian).
  std::vector<double> tilt_rad_, tilt_azimuth_rad_, drift_, reversion_s_, white_rad_, white_dof_;
};

// Angle (degrees) between two unit directions; NaN when either is missing.
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// One sequence for the statistics and the fit: its true poses (mm), frame spacing and the
// recorded directions (one per pose; may be null for SimulatedImuErrors).
struct ImuSequenceData {
  const std::vector<Eigen::Matrix3Xd>* poses = nullptr;
  double dt_s = 0.0;
  const std::vector<ImuDirections>* recorded = nullptr;
};

// Per-sensor mean and 95th percentile (nearest rank) of the angle between measured and true
// directions (degrees) over the frames where both exist; NaN for a sensor without any.
struct ImuErrorStats {
  std::vector<double> mean_deg, p95_deg;
};
ImuErrorStats RecordedImuErrors(const Skeleton& skeleton,
                                const std::vector<ImuSequenceData>& sequences);
// The same for the noise model, pooled over `realizations` simulations of every sequence
// (seeds derived from `seed`): the model's expected statistics.
ImuErrorStats SimulatedImuErrors(const Skeleton& skeleton, const ImuNoiseOptions& options,
                                 const std::vector<ImuSequenceData>& sequences,
                                 int realizations, uint64_t seed);

// Fits every sensor's values of the noise model (options.sensors) to recorded directions:
// θ_b, φ_b from the mean error in the limb frame; ψ_b(t), the turn about world Z left once the
// misalignment is removed (frames whose limb is at least 30° from vertical), gives τ_b =
// −dt / ln ρ₁ (ρ₁ its lag-one autocorrelation, τ in [0.5, 600] s) and σ_d = √(2 var ψ / τ); the
// rest, per axis, the white σ. Then, for each white-noise ν of {Gaussian, 10, 5, 3, 2},
// `iterations` rounds of moment matching on the model's expected statistics
// (SimulatedImuErrors): θ_b += mean_rec − mean_sim and (σ_d, σ_white) ×= (p95_rec − mean_rec)
// / (p95_sim − mean_sim); each sensor keeps the ν whose result is closest (largest of the mean
// and p95 differences), and `iterations` / 2 more rounds refine the combination. `report`
// (may be null) gets one line per round.
ImuNoiseOptions FitImuNoiseModel(const Skeleton& skeleton,
                                 const std::vector<ImuSequenceData>& sequences, int iterations,
                                 int realizations, uint64_t seed, std::ostream* report);

}  // namespace orpose::sim

#endif  // ORPOSE_SIM_IMU_MODEL_H_
