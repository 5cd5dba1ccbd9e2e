#ifndef ORPOSE_FACTORS_TEMPORAL_FACTOR_H_
#define ORPOSE_FACTORS_TEMPORAL_FACTOR_H_

#include "ceres/autodiff_cost_function.h"

namespace orpose {

// A joint's displacement between consecutive frames:
//
//   r = (X_t − X_{t−1}) / σ      (3 residuals, σ in mm)
//
// As a velocity prior of σ_v mm/s over frames Δt seconds apart, σ = σ_v Δt.
// Parameters: the joint at t−1 and at t (3 each, world mm).
class VelocityFactor {
 public:
  explicit VelocityFactor(double sigma_mm) : inverse_sigma_(1.0 / sigma_mm) {}

  template <typename T>
  bool operator()(const T* const previous, const T* const current, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = (current[i] - previous[i]) * T(inverse_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(double sigma_mm) {
    return new ceres::AutoDiffCostFunction<VelocityFactor, 3, 3, 3>(new VelocityFactor(sigma_mm));
  }

 private:
  const double inverse_sigma_;
};

// A joint's second difference over three equally spaced frames:
//
//   r = (X_{t+1} − 2 X_t + X_{t−1}) / σ      (3 residuals, σ in mm)
//
// As an acceleration prior of σ_a mm/s² over frames Δt seconds apart, σ = σ_a Δt². Zero for
// any motion at constant velocity. Parameters: the joint at t−1, t, t+1.
class AccelerationFactor {
 public:
  explicit AccelerationFactor(double sigma_mm) : inverse_sigma_(1.0 / sigma_mm) {}

  template <typename T>
  bool operator()(const T* const previous, const T* const current, const T* const next,
                  T* residual) const {
    for (int i = 0; i < 3; ++i) {
      residual[i] = (next[i] - T(2.0) * current[i] + previous[i]) * T(inverse_sigma_);
    }
    return true;
  }

  static ceres::CostFunction* Create(double sigma_mm) {
    return new ceres::AutoDiffCostFunction<AccelerationFactor, 3, 3, 3, 3>(
        new AccelerationFactor(sigma_mm));
  }

 private:
  const double inverse_sigma_;
};

}  // namespace orpose

#endif  // ORPOSE_FACTORS_TEMPORAL_FACTOR_H_
