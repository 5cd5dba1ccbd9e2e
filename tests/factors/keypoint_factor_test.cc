#include "factors/keypoint_factor.h"

#include <memory>
#include <vector>

#include "ceres/gradient_checker.h"
#include "gtest/gtest.h"

namespace orpose {
namespace {

Camera SimpleCamera(Distortion distortion = Distortion::kNone) {
  Camera camera;
  camera.fx = 100.0;
  camera.fy = 110.0;
  camera.cx = 5.0;
  camera.cy = -3.0;
  camera.width = camera.height = 200;
  camera.distortion = distortion;
  if (distortion != Distortion::kNone) {
    camera.k1 = -0.2;
    camera.k2 = 0.05;
    camera.k3 = 0.01;
    camera.p1 = 0.002;
    camera.p2 = -0.003;
  }
  return camera;
}

TEST(KeypointFactorTest, HandComputedResidualAndZeroAtTheTruth) {
  const Camera camera = SimpleCamera();
  // (40, −40, 1000) → (100·0.04 + 5, 110·(−0.04) − 3) = (9, −7.4).
  const double point[3] = {40.0, -40.0, 1000.0};
  const double* parameters[] = {point};
  double residual[2];
  std::unique_ptr<ceres::CostFunction> cost(
      KeypointFactor::Create(&camera, Eigen::Vector2d(6.0, -2.4), 2.0));
  ASSERT_TRUE(cost->Evaluate(parameters, residual, nullptr));
  EXPECT_NEAR(residual[0], 1.5, 1e-12);
  EXPECT_NEAR(residual[1], -2.5, 1e-12);

  std::unique_ptr<ceres::CostFunction> at_truth(
      KeypointFactor::Create(&camera, Eigen::Vector2d(9.0, -7.4), 2.0));
  ASSERT_TRUE(at_truth->Evaluate(parameters, residual, nullptr));
  EXPECT_NEAR(residual[0], 0.0, 1e-12);
  EXPECT_NEAR(residual[1], 0.0, 1e-12);
}

TEST(KeypointFactorTest, UsesTheDistortedProjection) {
  const Camera camera = SimpleCamera(Distortion::kOpenCv);
  const Eigen::Vector3d point(300.0, -200.0, 1000.0);
  const Eigen::Vector2d pixel = *camera.Project(point);
  std::unique_ptr<ceres::CostFunction> cost(KeypointFactor::Create(&camera, pixel, 1.0));
  const double* parameters[] = {point.data()};
  double residual[2];
  ASSERT_TRUE(cost->Evaluate(parameters, residual, nullptr));
  EXPECT_NEAR(residual[0], 0.0, 1e-9);
  EXPECT_NEAR(residual[1], 0.0, 1e-9);
}

TEST(KeypointFactorTest, JacobianMatchesNumericDifferentiation) {
  for (const Distortion distortion : {Distortion::kNone, Distortion::kOpenCv, Distortion::kH36m}) {
    const Camera camera = SimpleCamera(distortion);
    std::unique_ptr<ceres::CostFunction> cost(
        KeypointFactor::Create(&camera, Eigen::Vector2d(12.0, -20.0), 3.0));
    ceres::NumericDiffOptions numeric_options;
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    ceres::GradientChecker checker(cost.get(), no_manifolds, numeric_options);
    for (Eigen::Vector3d point : {Eigen::Vector3d(47.3, -33.1, 1000.0),
                                  Eigen::Vector3d(-320.0, 250.0, 1500.0)}) {
      double* parameters[] = {point.data()};
      ceres::GradientChecker::ProbeResults results;
      EXPECT_TRUE(checker.Probe(parameters, 1e-6, &results))
          << DistortionName(distortion) << "\n" << results.error_log;
    }
  }
}

TEST(KeypointFactorTest, BehindTheCameraFailsTheEvaluation) {
  const Camera camera = SimpleCamera();
  std::unique_ptr<ceres::CostFunction> cost(
      KeypointFactor::Create(&camera, Eigen::Vector2d(9.0, -7.4), 2.0));
  const double behind[3] = {-40.0, 40.0, -1000.0};
  const double* parameters[] = {behind};
  double residual[2];
  EXPECT_FALSE(cost->Evaluate(parameters, residual, nullptr));
  const double too_close[3] = {0.0, 0.0, 0.5};  // Z below Camera::kMinDepthMm
  parameters[0] = too_close;
  EXPECT_FALSE(cost->Evaluate(parameters, residual, nullptr));
}

}  // namespace
}  // namespace orpose
