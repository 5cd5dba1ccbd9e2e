#ifndef ORPOSE_FACTORS_KEYPOINT_FACTOR_H_
#define ORPOSE_FACTORS_KEYPOINT_FACTOR_H_

#include "Eigen/Core"
#include "ceres/autodiff_cost_function.h"
#include "core/camera.h"

namespace orpose {

// Reprojection error to a 2D keypoint (the heatmap's sub-pixel maximum), in image pixels:
//
//   r = (π(X) − p) / σ_px      (2 residuals)
//
// π is the full camera model (distortion included), p the keypoint in image pixels. The
// keypoint's confidence weights the term through the loss (solvers/ceres_options.h), not
// here. Behind the camera there is no pixel and the evaluation fails (returns false): Ceres
// then rejects the step; the solvers drop a view whose seed is already behind its camera.
// Parameter: the joint (3, world mm).
class KeypointFactor {
 public:
  // `camera` must outlive the cost function; sigma_px > 0.
  KeypointFactor(const Camera* camera, const Eigen::Vector2d& keypoint_in_image, double sigma_px)
      : camera_(camera), keypoint_in_image_(keypoint_in_image), inverse_sigma_(1.0 / sigma_px) {}

  template <typename T>
  bool operator()(const T* const joint_in_world, T* residual) const {
    T pixel[2];
    if (!camera_->ProjectToPixel(joint_in_world, pixel)) return false;
    residual[0] = (pixel[0] - T(keypoint_in_image_.x())) * T(inverse_sigma_);
    residual[1] = (pixel[1] - T(keypoint_in_image_.y())) * T(inverse_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(const Camera* camera, const Eigen::Vector2d& keypoint_in_image,
                                     double sigma_px) {
    return new ceres::AutoDiffCostFunction<KeypointFactor, 2, 3>(
        new KeypointFactor(camera, keypoint_in_image, sigma_px));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Camera* const camera_;
  const Eigen::Vector2d keypoint_in_image_;
  const double inverse_sigma_;
};

}  // namespace orpose

#endif  // ORPOSE_FACTORS_KEYPOINT_FACTOR_H_
