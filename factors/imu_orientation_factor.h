#ifndef ORPOSE_FACTORS_IMU_ORIENTATION_FACTOR_H_
#define ORPOSE_FACTORS_IMU_ORIENTATION_FACTOR_H_

#include <cmath>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "ceres/autodiff_cost_function.h"

namespace orpose {

namespace factors_internal {

// d / ‖d‖_ε with ‖d‖_ε = sqrt(‖d‖² + ε²): the unit limb vector, 0 for a zero-length limb.
template <typename T>
void SafeUnitVector(const T* parent, const T* child, double epsilon, T* unit) {
  using std::sqrt;
  T d[3];
  T squared_norm(epsilon * epsilon);
  for (int i = 0; i < 3; ++i) {
    d[i] = child[i] - parent[i];
    squared_norm += d[i] * d[i];
  }
  const T inverse_norm = T(1.0) / sqrt(squared_norm);
  for (int i = 0; i < 3; ++i) unit[i] = d[i] * inverse_norm;
}

}  // namespace factors_internal

// A limb's unit vector against the direction its IMU measures (both world frame):
//
//   r = (d / ‖d‖_ε − u) / σ_ori,   d = X_child − X_parent   (3 residuals)
//
// ‖r‖ σ_ori = 2 sin(θ/2) for the angle θ between them, ≈ θ for small angles, so σ_ori is in
// radians. ε = kEpsilonMm makes a zero-length limb well defined (r = −u / σ_ori).
// Parameters: the parent joint and the child joint (3 each, world mm).
class ImuOrientationFactor {
 public:
  static constexpr double kEpsilonMm = 1e-3;

  // `direction` unit; sigma_rad > 0.
  ImuOrientationFactor(const Eigen::Vector3d& direction, double sigma_rad)
      : direction_(direction), inverse_sigma_(1.0 / sigma_rad) {}

  template <typename T>
  bool operator()(const T* const parent, const T* const child, T* residual) const {
    T unit[3];
    factors_internal::SafeUnitVector(parent, child, kEpsilonMm, unit);
    for (int i = 0; i < 3; ++i) residual[i] = (unit[i] - T(direction_[i])) * T(inverse_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& direction, double sigma_rad) {
    return new ceres::AutoDiffCostFunction<ImuOrientationFactor, 3, 3, 3>(
        new ImuOrientationFactor(direction, sigma_rad));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Eigen::Vector3d direction_;
  const double inverse_sigma_;
};

// The same with a constant rotation offset q of the IMU (its world calibration error),
// estimated with the poses: the measured direction u is corrected to q u before comparison.
//
//   r = (d / ‖d‖_ε − R(q) u) / σ_ori   (3 residuals)
//
// q is an Eigen quaternion (x, y, z, w storage, ceres::EigenQuaternionManifold); q and −q
// give the same residual. Parameters: parent joint (3), child joint (3), offset q (4).
class ImuOrientationOffsetFactor {
 public:
  ImuOrientationOffsetFactor(const Eigen::Vector3d& direction, double sigma_rad)
      : direction_(direction), inverse_sigma_(1.0 / sigma_rad) {}

  template <typename T>
  bool operator()(const T* const parent, const T* const child, const T* const offset,
                  T* residual) const {
    T unit[3];
    factors_internal::SafeUnitVector(parent, child, ImuOrientationFactor::kEpsilonMm, unit);
    const Eigen::Map<const Eigen::Quaternion<T>> q(offset);
    // q may drift off unit norm inside a numeric-differentiation probe: normalise.
    const Eigen::Matrix<T, 3, 1> corrected = q.normalized() * direction_.cast<T>();
    for (int i = 0; i < 3; ++i) residual[i] = (unit[i] - corrected[i]) * T(inverse_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& direction, double sigma_rad) {
    return new ceres::AutoDiffCostFunction<ImuOrientationOffsetFactor, 3, 3, 3, 4>(
        new ImuOrientationOffsetFactor(direction, sigma_rad));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Eigen::Vector3d direction_;
  const double inverse_sigma_;
};

// A prior keeping a rotation offset q small:
//
//   r = 2 sign(w) vec(q) / σ_prior    (3 residuals, ≈ the rotation vector of q / σ_prior)
//
// sign(w) makes q and −q (the same rotation) give the same residual. σ_prior in radians.
class RotationPriorFactor {
 public:
  explicit RotationPriorFactor(double sigma_rad) : inverse_sigma_(1.0 / sigma_rad) {}

  template <typename T>
  bool operator()(const T* const offset, T* residual) const {
    // Eigen storage: offset = (x, y, z, w).
    const T sign = offset[3] < T(0.0) ? T(-1.0) : T(1.0);
    for (int i = 0; i < 3; ++i) residual[i] = T(2.0) * sign * offset[i] * T(inverse_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(double sigma_rad) {
    return new ceres::AutoDiffCostFunction<RotationPriorFactor, 3, 4>(
        new RotationPriorFactor(sigma_rad));
  }

 private:
  const double inverse_sigma_;
};

}  // namespace orpose

#endif  // ORPOSE_FACTORS_IMU_ORIENTATION_FACTOR_H_
