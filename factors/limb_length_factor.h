#ifndef ORPOSE_FACTORS_LIMB_LENGTH_FACTOR_H_
#define ORPOSE_FACTORS_LIMB_LENGTH_FACTOR_H_

#include <cmath>

#include "ceres/autodiff_cost_function.h"

namespace orpose {

// The length of a limb against its template length:
//
//   r = (‖X_child − X_parent‖_ε − l̃) / σ_len,   ‖d‖_ε = sqrt(‖d‖² + ε²)
//
// ε = kEpsilonMm keeps the norm differentiable at a zero-length limb (the gradient there is
// 0, not NaN) and changes a real limb's length by less than ε² / 2l (≈ 1e-9 mm).
// Parameters: the parent joint and the child joint (3 each, world mm).
class LimbLengthFactor {
 public:
  static constexpr double kEpsilonMm = 1e-3;

  // sigma_mm > 0.
  LimbLengthFactor(double length_mm, double sigma_mm)
      : length_mm_(length_mm), inverse_sigma_(1.0 / sigma_mm) {}

  template <typename T>
  bool operator()(const T* const parent, const T* const child, T* residual) const {
    using std::sqrt;
    T squared_norm(kEpsilonMm * kEpsilonMm);
    for (int i = 0; i < 3; ++i) {
      const T d = child[i] - parent[i];
      squared_norm += d * d;
    }
    residual[0] = (sqrt(squared_norm) - T(length_mm_)) * T(inverse_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(double length_mm, double sigma_mm) {
    return new ceres::AutoDiffCostFunction<LimbLengthFactor, 1, 3, 3>(
        new LimbLengthFactor(length_mm, sigma_mm));
  }

 private:
  const double length_mm_;
  const double inverse_sigma_;
};

// The length of a limb against a length that is itself a variable (a subject's own limb
// length, shared by every frame of a clip):
//
//   r = (‖X_child − X_parent‖_ε − l) / σ_len
//
// ε as in LimbLengthFactor. Parameters: the parent joint, the child joint (3 each, world mm)
// and the length l (1, mm).
class SharedLimbLengthFactor {
 public:
  // sigma_mm > 0.
  explicit SharedLimbLengthFactor(double sigma_mm) : inverse_sigma_(1.0 / sigma_mm) {}

  template <typename T>
  bool operator()(const T* const parent, const T* const child, const T* const length,
                  T* residual) const {
    using std::sqrt;
    T squared_norm(LimbLengthFactor::kEpsilonMm * LimbLengthFactor::kEpsilonMm);
    for (int i = 0; i < 3; ++i) {
      const T d = child[i] - parent[i];
      squared_norm += d * d;
    }
    residual[0] = (sqrt(squared_norm) - length[0]) * T(inverse_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(double sigma_mm) {
    return new ceres::AutoDiffCostFunction<SharedLimbLengthFactor, 1, 3, 3, 1>(
        new SharedLimbLengthFactor(sigma_mm));
  }

 private:
  const double inverse_sigma_;
};

// A prior on a limb-length variable: r = (l − l̃) / σ, l̃ the template length (mm).
// Parameter: the length l (1, mm).
class LimbLengthPriorFactor {
 public:
  // sigma_mm > 0.
  LimbLengthPriorFactor(double template_mm, double sigma_mm)
      : template_mm_(template_mm), inverse_sigma_(1.0 / sigma_mm) {}

  template <typename T>
  bool operator()(const T* const length, T* residual) const {
    residual[0] = (length[0] - T(template_mm_)) * T(inverse_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(double template_mm, double sigma_mm) {
    return new ceres::AutoDiffCostFunction<LimbLengthPriorFactor, 1, 1>(
        new LimbLengthPriorFactor(template_mm, sigma_mm));
  }

 private:
  const double template_mm_;
  const double inverse_sigma_;
};

}  // namespace orpose

#endif  // ORPOSE_FACTORS_LIMB_LENGTH_FACTOR_H_
