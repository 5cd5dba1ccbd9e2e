#include "sim/imu_model.h"

#include <cmath>

#include "Eigen/Geometry"
#include "core/status_macros.h"
#include "sim/detector.h"

namespace orpose::sim {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

Eigen::Matrix3d RotationFromVector(const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rotation_vector / angle).toRotationMatrix();
}

}  // namespace

absl::Status ParseImuNoiseOptions(const ConfigNode& node, ImuNoiseOptions* options) {
  std::string mode = options->ideal ? "ideal" : "noisy";
  ORPOSE_RETURN_IF_ERROR(node.GetEnum("mode", {"noisy", "ideal"}, &mode));
  options->ideal = mode == "ideal";
  ORPOSE_RETURN_IF_ERROR(
      node.GetInRange("misalignment_min_deg", 0.0, 90.0, &options->misalignment_min_deg));
  ORPOSE_RETURN_IF_ERROR(
      node.GetInRange("misalignment_max_deg", 0.0, 90.0, &options->misalignment_max_deg));
  ORPOSE_RETURN_IF_ERROR(node.GetInRange("heading_drift_deg_per_sqrt_s", 0.0, 90.0,
                                         &options->heading_drift_deg_per_sqrt_s));
  ORPOSE_RETURN_IF_ERROR(
      node.GetInRange("heading_reversion_s", 0.0, 1e6, &options->heading_reversion_s));
  ORPOSE_RETURN_IF_ERROR(node.GetInRange("white_noise_deg", 0.0, 90.0, &options->white_noise_deg));
  if (options->misalignment_max_deg < options->misalignment_min_deg) {
    return node.Error("misalignment_max_deg", "must be >= misalignment_min_deg");
  }
  return node.CheckNoUnknownKeys();
}

YAML::Node ImuNoiseOptionsToYaml(const ImuNoiseOptions& options) {
  YAML::Node node;
  node["mode"] = options.ideal ? "ideal" : "noisy";
  node["misalignment_min_deg"] = options.misalignment_min_deg;
  node["misalignment_max_deg"] = options.misalignment_max_deg;
  node["heading_drift_deg_per_sqrt_s"] = options.heading_drift_deg_per_sqrt_s;
  node["heading_reversion_s"] = options.heading_reversion_s;
  node["white_noise_deg"] = options.white_noise_deg;
  return node;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (IsMissing(a) || IsMissing(b)) return NAN;
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDegToRad;
}

ImuNoiseModel::ImuNoiseModel(const Skeleton& skeleton, const ImuNoiseOptions& options,
                             std::mt19937_64* rng)
    : skeleton_(skeleton), options_(options) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int b = 0; b < skeleton.num_imu_limbs(); ++b) {
    const double angle = options.misalignment_min_deg +
                         uniform(*rng) * (options.misalignment_max_deg - options.misalignment_min_deg);
    const double azimuth = 2.0 * 3.14159265358979323846 * uniform(*rng);
    tilt_rad_.push_back(angle * kDegToRad);
    tilt_azimuth_rad_.push_back(azimuth);
  }
}

Eigen::Vector3d ImuNoiseModel::Misaligned(int sensor, const Eigen::Vector3d& d,
                                          const Eigen::Matrix3d& heading) const {
  // Limb frame: x = d, y = the heading's left axis made orthogonal to d (its forward axis
  // when the limb points sideways), z = x × y.
  Eigen::Vector3d y = heading.col(0) - heading.col(0).dot(d) * d;
  if (y.norm() < 0.3) y = heading.col(1) - heading.col(1).dot(d) * d;
  y.normalize();
  const Eigen::Vector3d z = d.cross(y);
  const double tilt = tilt_rad_[sensor], azimuth = tilt_azimuth_rad_[sensor];
  return std::cos(tilt) * d +
         std::sin(tilt) * (std::cos(azimuth) * y + std::sin(azimuth) * z);
}

std::vector<ImuDirections> ImuNoiseModel::SimulateSequence(
    const std::vector<Eigen::Matrix3Xd>& poses, double dt_s, std::mt19937_64* rng) const {
  const int num_sensors = skeleton_.num_imu_limbs();
  std::normal_distribution<double> normal(0.0, 1.0);
  const double sigma_d = options_.heading_drift_deg_per_sqrt_s * kDegToRad;
  const double tau = options_.heading_reversion_s;
  std::vector<double> heading(num_sensors, 0.0);
  for (int b = 0; b < num_sensors; ++b) {
    const double start = normal(*rng);
    if (tau > 0) heading[b] = sigma_d * std::sqrt(tau / 2.0) * start;
  }
  // Exact discretisation of the OU process: ψ' = a ψ + σ_d √((1 − a²) τ / 2) n.
  const double decay = tau > 0 ? std::exp(-dt_s / tau) : 1.0;
  const double step = tau > 0 ? sigma_d * std::sqrt((1.0 - decay * decay) * tau / 2.0)
                              : sigma_d * std::sqrt(dt_s);
  std::vector<ImuDirections> out;
  out.reserve(poses.size());
  for (size_t f = 0; f < poses.size(); ++f) {
    const ImuDirections truth = ImuDirectionsFromPose(skeleton_, poses[f]);
    if (f > 0) {
      for (int b = 0; b < num_sensors; ++b) heading[b] = decay * heading[b] + step * normal(*rng);
    }
    const Eigen::Matrix3d body = HeadingFrame(skeleton_, poses[f]);
    ImuDirections measured(3, num_sensors);
    for (int b = 0; b < num_sensors; ++b) {
      const Eigen::Vector3d white(normal(*rng), normal(*rng), normal(*rng));
      const Eigen::Vector3d d = truth.col(b);
      if (options_.ideal || IsMissing(d)) {
        measured.col(b) = d;
        continue;
      }
      const Eigen::Matrix3d drift =
          Eigen::AngleAxisd(heading[b], Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Matrix3d noise = RotationFromVector(options_.white_noise_deg * kDegToRad * white);
      measured.col(b) = (drift * noise * Misaligned(b, d, body)).normalized();
    }
    out.push_back(std::move(measured));
  }
  return out;
}

}  // namespace orpose::sim
