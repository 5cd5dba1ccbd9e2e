#include "factors/limb_length_factor.h"

#include <cmath>
#include <memory>
#include <vector>

#include "ceres/gradient_checker.h"
#include "gtest/gtest.h"

namespace orpose {
namespace {

double Evaluate(const ceres::CostFunction& cost, const double* parent, const double* child,
                double* jacobian_parent = nullptr, double* jacobian_child = nullptr) {
  const double* parameters[] = {parent, child};
  double* jacobians[] = {jacobian_parent, jacobian_child};
  double residual = 0.0;
  EXPECT_TRUE(cost.Evaluate(parameters, &residual, jacobian_parent ? jacobians : nullptr));
  return residual;
}

TEST(LimbLengthFactorTest, HandComputedResidualAndZeroAtTheTruth) {
  const double parent[3] = {10.0, 20.0, 30.0};
  const double child[3] = {310.0, 420.0, 30.0};  // 300-400-500 triangle
  std::unique_ptr<ceres::CostFunction> cost(LimbLengthFactor::Create(450.0, 10.0));
  EXPECT_NEAR(Evaluate(*cost, parent, child), 5.0, 1e-9);
  std::unique_ptr<ceres::CostFunction> exact(LimbLengthFactor::Create(500.0, 10.0));
  EXPECT_NEAR(Evaluate(*exact, parent, child), 0.0, 1e-9);
  std::unique_ptr<ceres::CostFunction> longer(LimbLengthFactor::Create(520.0, 4.0));
  EXPECT_NEAR(Evaluate(*longer, parent, child), -5.0, 1e-9);
}

TEST(LimbLengthFactorTest, JacobianMatchesNumericDifferentiation) {
  std::unique_ptr<ceres::CostFunction> cost(LimbLengthFactor::Create(450.0, 10.0));
  ceres::NumericDiffOptions numeric_options;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, numeric_options);
  double parent[3] = {10.0, 20.0, 30.0};
  double child[3] = {-210.0, 320.0, 130.0};
  double* parameters[] = {parent, child};
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(parameters, 1e-6, &results)) << results.error_log;
}

TEST(LimbLengthFactorTest, ZeroLengthLimbIsFiniteWithZeroGradient) {
  std::unique_ptr<ceres::CostFunction> cost(LimbLengthFactor::Create(450.0, 10.0));
  const double point[3] = {100.0, -50.0, 900.0};
  double jacobian_parent[3], jacobian_child[3];
  const double residual = Evaluate(*cost, point, point, jacobian_parent, jacobian_child);
  EXPECT_NEAR(residual, (LimbLengthFactor::kEpsilonMm - 450.0) / 10.0, 1e-12);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::isfinite(jacobian_parent[i]));
    EXPECT_EQ(jacobian_parent[i], 0.0);
    EXPECT_EQ(jacobian_child[i], 0.0);
  }
}

}  // namespace
}  // namespace orpose
