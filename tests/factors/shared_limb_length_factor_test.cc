#include <memory>
#include <vector>

#include "ceres/gradient_checker.h"
#include "factors/limb_length_factor.h"
#include "gtest/gtest.h"

namespace orpose {
namespace {

TEST(SharedLimbLengthFactorTest, HandComputedResidualAndZeroAtTheTruth) {
  const double parent[3] = {10.0, 20.0, 30.0};
  const double child[3] = {310.0, 420.0, 30.0};  // 300-400-500 triangle
  std::unique_ptr<ceres::CostFunction> cost(SharedLimbLengthFactor::Create(10.0));
  for (const auto& [length, expected] : std::vector<std::pair<double, double>>{
           {450.0, 5.0}, {500.0, 0.0}, {520.0, -2.0}}) {
    const double* parameters[] = {parent, child, &length};
    double residual = 1.0;
    ASSERT_TRUE(cost->Evaluate(parameters, &residual, nullptr));
    EXPECT_NEAR(residual, expected, 1e-9) << length;
  }
}

TEST(SharedLimbLengthFactorTest, JacobianMatchesNumericDifferentiation) {
  std::unique_ptr<ceres::CostFunction> cost(SharedLimbLengthFactor::Create(10.0));
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, ceres::NumericDiffOptions());
  double parent[3] = {10.0, 20.0, 30.0};
  double child[3] = {-210.0, 320.0, 130.0};
  double length = 333.0;
  double* parameters[] = {parent, child, &length};
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(parameters, 1e-6, &results)) << results.error_log;
}

TEST(SharedLimbLengthFactorTest, ZeroLengthLimbIsFinite) {
  std::unique_ptr<ceres::CostFunction> cost(SharedLimbLengthFactor::Create(10.0));
  const double point[3] = {100.0, -50.0, 900.0};
  const double length = 450.0;
  const double* parameters[] = {point, point, &length};
  double residual = 0.0, jacobian_parent[3], jacobian_child[3], jacobian_length[1];
  double* jacobians[] = {jacobian_parent, jacobian_child, jacobian_length};
  ASSERT_TRUE(cost->Evaluate(parameters, &residual, jacobians));
  EXPECT_NEAR(residual, (LimbLengthFactor::kEpsilonMm - 450.0) / 10.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(jacobian_parent[i], 0.0);
  EXPECT_DOUBLE_EQ(jacobian_length[0], -0.1);
}

TEST(LimbLengthPriorFactorTest, HandComputedResidualAndJacobian) {
  std::unique_ptr<ceres::CostFunction> cost(LimbLengthPriorFactor::Create(153.0, 30.0));
  const double length = 183.0;
  const double* parameters[] = {&length};
  double residual = 0.0, jacobian[1];
  double* jacobians[] = {jacobian};
  ASSERT_TRUE(cost->Evaluate(parameters, &residual, jacobians));
  EXPECT_NEAR(residual, 1.0, 1e-12);
  EXPECT_NEAR(jacobian[0], 1.0 / 30.0, 1e-12);
  const double at_template = 153.0;
  const double* at_template_parameters[] = {&at_template};
  ASSERT_TRUE(cost->Evaluate(at_template_parameters, &residual, nullptr));
  EXPECT_EQ(residual, 0.0);
}

}  // namespace
}  // namespace orpose
