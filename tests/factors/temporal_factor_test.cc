#include "factors/temporal_factor.h"

#include <memory>
#include <vector>

#include "Eigen/Core"
#include "ceres/gradient_checker.h"
#include "gtest/gtest.h"

namespace orpose {
namespace {

TEST(VelocityFactorTest, HandComputedResidualAndZeroWhenStill) {
  std::unique_ptr<ceres::CostFunction> cost(VelocityFactor::Create(5.0));
  const double previous[3] = {100.0, 200.0, 300.0};
  const double current[3] = {110.0, 195.0, 300.0};
  const double* parameters[] = {previous, current};
  Eigen::Vector3d residual;
  ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
  EXPECT_NEAR((residual - Eigen::Vector3d(2.0, -1.0, 0.0)).norm(), 0.0, 1e-12);
  parameters[1] = previous;
  ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
  EXPECT_EQ(residual.norm(), 0.0);
}

TEST(AccelerationFactorTest, HandComputedResidualAndZeroAtConstantVelocity) {
  std::unique_ptr<ceres::CostFunction> cost(AccelerationFactor::Create(2.0));
  const double a[3] = {0.0, 0.0, 0.0};
  const double b[3] = {10.0, 20.0, -5.0};
  const double c[3] = {20.0, 40.0, -10.0};
  const double* parameters[] = {a, b, c};
  Eigen::Vector3d residual;
  ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
  EXPECT_NEAR(residual.norm(), 0.0, 1e-12);
  const double d[3] = {24.0, 40.0, -12.0};  // (24 − 20, 0, −12 + 10) / 2
  parameters[2] = d;
  ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
  EXPECT_NEAR((residual - Eigen::Vector3d(2.0, 0.0, -1.0)).norm(), 0.0, 1e-12);
}

TEST(TemporalFactorTest, JacobiansMatchNumericDifferentiation) {
  ceres::NumericDiffOptions numeric_options;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  double a[3] = {1.0, 2.0, 3.0}, b[3] = {15.0, -4.0, 9.0}, c[3] = {30.0, 1.0, 2.0};
  {
    std::unique_ptr<ceres::CostFunction> cost(VelocityFactor::Create(7.0));
    ceres::GradientChecker checker(cost.get(), no_manifolds, numeric_options);
    double* parameters[] = {a, b};
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(parameters, 1e-7, &results)) << results.error_log;
  }
  {
    std::unique_ptr<ceres::CostFunction> cost(AccelerationFactor::Create(3.0));
    ceres::GradientChecker checker(cost.get(), no_manifolds, numeric_options);
    double* parameters[] = {a, b, c};
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(parameters, 1e-7, &results)) << results.error_log;
  }
}

}  // namespace
}  // namespace orpose
