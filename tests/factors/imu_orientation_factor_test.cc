#include "factors/imu_orientation_factor.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "Eigen/Geometry"
#include "ceres/gradient_checker.h"
#include "ceres/manifold.h"
#include "gtest/gtest.h"

namespace orpose {
namespace {

Eigen::Vector3d Residual(const ceres::CostFunction& cost, const std::vector<const double*>& blocks) {
  Eigen::Vector3d residual;
  EXPECT_TRUE(cost.Evaluate(blocks.data(), residual.data(), nullptr));
  return residual;
}

TEST(ImuOrientationFactorTest, HandComputedResidualAndZeroAtTheTruth) {
  const double parent[3] = {100.0, 200.0, 300.0};
  const double child[3] = {100.0, 200.0, 800.0};  // limb along +Z
  const double sigma = 0.1;
  std::unique_ptr<ceres::CostFunction> aligned(
      ImuOrientationFactor::Create(Eigen::Vector3d::UnitZ(), sigma));
  EXPECT_NEAR(Residual(*aligned, {parent, child}).norm(), 0.0, 1e-9);

  std::unique_ptr<ceres::CostFunction> orthogonal(
      ImuOrientationFactor::Create(Eigen::Vector3d::UnitX(), sigma));
  const Eigen::Vector3d r = Residual(*orthogonal, {parent, child});
  EXPECT_NEAR(r.x(), -1.0 / sigma, 1e-9);
  EXPECT_NEAR(r.y(), 0.0, 1e-9);
  EXPECT_NEAR(r.z(), 1.0 / sigma, 1e-9);
  // ‖r‖ σ = 2 sin(θ / 2) for θ = 90°.
  EXPECT_NEAR(r.norm() * sigma, 2.0 * std::sin(M_PI / 4.0), 1e-9);
}

TEST(ImuOrientationFactorTest, IndependentOfTheLimbsLength) {
  const Eigen::Vector3d direction = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  std::unique_ptr<ceres::CostFunction> cost(ImuOrientationFactor::Create(direction, 0.2));
  const double parent[3] = {0.0, 0.0, 0.0};
  const double near_child[3] = {30.0, 40.0, 12.0};
  const double far_child[3] = {300.0, 400.0, 120.0};
  EXPECT_NEAR((Residual(*cost, {parent, near_child}) - Residual(*cost, {parent, far_child})).norm(),
              0.0, 1e-6);
}

TEST(ImuOrientationFactorTest, JacobianMatchesNumericDifferentiation) {
  std::unique_ptr<ceres::CostFunction> cost(
      ImuOrientationFactor::Create(Eigen::Vector3d(0.3, -0.4, 0.866).normalized(), 0.15));
  ceres::NumericDiffOptions numeric_options;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, numeric_options);
  double parent[3] = {10.0, 20.0, 30.0};
  double child[3] = {-210.0, 320.0, 130.0};
  double* parameters[] = {parent, child};
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(parameters, 1e-6, &results)) << results.error_log;
}

TEST(ImuOrientationFactorTest, ZeroLengthLimbIsFinite) {
  const Eigen::Vector3d direction = Eigen::Vector3d::UnitY();
  std::unique_ptr<ceres::CostFunction> cost(ImuOrientationFactor::Create(direction, 0.5));
  const double point[3] = {1.0, 2.0, 3.0};
  const double* parameters[] = {point, point};
  double residual[3];
  double jacobian_parent[9], jacobian_child[9];
  double* jacobians[] = {jacobian_parent, jacobian_child};
  ASSERT_TRUE(cost->Evaluate(parameters, residual, jacobians));
  EXPECT_NEAR(residual[0], 0.0, 1e-12);
  EXPECT_NEAR(residual[1], -2.0, 1e-12);
  EXPECT_NEAR(residual[2], 0.0, 1e-12);
  for (int i = 0; i < 9; ++i) {
    EXPECT_TRUE(std::isfinite(jacobian_parent[i]));
    EXPECT_TRUE(std::isfinite(jacobian_child[i]));
  }
}

// GradientChecker flags structural zeros of a Jacobian (rotating about axis i leaves component
// i unchanged) against numeric noise of 1e-13 as relative errors of 1; compare the local
// (tangent-space) Jacobians with a tolerance relative to their norm instead.
void ExpectLocalJacobiansMatch(const ceres::GradientChecker::ProbeResults& results,
                               double tolerance) {
  ASSERT_TRUE(results.return_value);
  ASSERT_EQ(results.local_jacobians.size(), results.local_numeric_jacobians.size());
  for (size_t b = 0; b < results.local_jacobians.size(); ++b) {
    const ceres::Matrix& analytic = results.local_jacobians[b];
    const ceres::Matrix& numeric = results.local_numeric_jacobians[b];
    EXPECT_LE((analytic - numeric).norm(), tolerance * std::max(1.0, numeric.norm()))
        << "block " << b << "\nanalytic\n" << analytic << "\nnumeric\n" << numeric;
  }
}

// Eigen storage (x, y, z, w) of a quaternion.
Eigen::Vector4d Storage(const Eigen::Quaterniond& q) { return q.coeffs(); }

TEST(ImuOrientationOffsetFactorTest, OffsetCorrectsTheMeasuredDirection) {
  const double parent[3] = {0.0, 0.0, 0.0};
  const double child[3] = {0.0, 0.0, 400.0};  // limb along +Z
  // The IMU reports +X; a rotation of −90° about Y maps +X to +Z.
  std::unique_ptr<ceres::CostFunction> cost(
      ImuOrientationOffsetFactor::Create(Eigen::Vector3d::UnitX(), 0.1));
  const Eigen::Quaterniond offset(Eigen::AngleAxisd(-M_PI / 2.0, Eigen::Vector3d::UnitY()));
  const Eigen::Vector4d q = Storage(offset);
  const Eigen::Vector4d minus_q = -q;
  EXPECT_NEAR(Residual(*cost, {parent, child, q.data()}).norm(), 0.0, 1e-9);
  EXPECT_NEAR(Residual(*cost, {parent, child, minus_q.data()}).norm(), 0.0, 1e-9);

  // Identity offset: the plain factor's residual.
  const Eigen::Vector4d identity(0.0, 0.0, 0.0, 1.0);
  std::unique_ptr<ceres::CostFunction> plain(
      ImuOrientationFactor::Create(Eigen::Vector3d::UnitX(), 0.1));
  EXPECT_NEAR((Residual(*cost, {parent, child, identity.data()}) -
               Residual(*plain, {parent, child})).norm(),
              0.0, 1e-12);
}

TEST(ImuOrientationOffsetFactorTest, QAndMinusQGiveTheSameResidual) {
  std::unique_ptr<ceres::CostFunction> cost(
      ImuOrientationOffsetFactor::Create(Eigen::Vector3d(0.2, 0.5, 0.8).normalized(), 0.1));
  const double parent[3] = {10.0, 20.0, 30.0};
  const double child[3] = {-210.0, 320.0, 130.0};
  const Eigen::Vector4d q =
      Storage(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, -2, 0.5).normalized())));
  const Eigen::Vector4d minus_q = -q;
  EXPECT_NEAR((Residual(*cost, {parent, child, q.data()}) -
               Residual(*cost, {parent, child, minus_q.data()})).norm(),
              0.0, 1e-12);
}

TEST(ImuOrientationOffsetFactorTest, JacobianMatchesNumericDifferentiationOnTheManifold) {
  std::unique_ptr<ceres::CostFunction> cost(
      ImuOrientationOffsetFactor::Create(Eigen::Vector3d(0.2, 0.5, 0.8).normalized(), 0.1));
  ceres::EigenQuaternionManifold quaternion_manifold;
  const std::vector<const ceres::Manifold*> manifolds = {nullptr, nullptr, &quaternion_manifold};
  ceres::NumericDiffOptions numeric_options;
  ceres::GradientChecker checker(cost.get(), &manifolds, numeric_options);
  double parent[3] = {10.0, 20.0, 30.0};
  double child[3] = {-210.0, 320.0, 130.0};
  Eigen::Vector4d q =
      Storage(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, -2, 0.5).normalized())));
  double* parameters[] = {parent, child, q.data()};
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(parameters, 1e-6, &results);
  ExpectLocalJacobiansMatch(results, 1e-8);
}

TEST(RotationPriorFactorTest, HandComputedValueAndQAndMinusQ) {
  const double angle = 0.2;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 2).normalized();
  const Eigen::Vector4d q = Storage(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)));
  const Eigen::Vector4d minus_q = -q;
  const double sigma = 0.05;
  std::unique_ptr<ceres::CostFunction> cost(RotationPriorFactor::Create(sigma));
  const double* parameters[] = {q.data()};
  Eigen::Vector3d residual;
  ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
  // 2 sin(θ/2) axis / σ.
  EXPECT_NEAR((residual - 2.0 * std::sin(angle / 2.0) * axis / sigma).norm(), 0.0, 1e-12);
  Eigen::Vector3d residual_minus;
  parameters[0] = minus_q.data();
  ASSERT_TRUE(cost->Evaluate(parameters, residual_minus.data(), nullptr));
  EXPECT_NEAR((residual - residual_minus).norm(), 0.0, 1e-12);

  const Eigen::Vector4d identity(0.0, 0.0, 0.0, 1.0);
  parameters[0] = identity.data();
  ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
  EXPECT_EQ(residual.norm(), 0.0);
}

TEST(RotationPriorFactorTest, JacobianMatchesNumericDifferentiationOnTheManifold) {
  std::unique_ptr<ceres::CostFunction> cost(RotationPriorFactor::Create(0.05));
  ceres::EigenQuaternionManifold quaternion_manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&quaternion_manifold};
  ceres::NumericDiffOptions numeric_options;
  ceres::GradientChecker checker(cost.get(), &manifolds, numeric_options);
  Eigen::Vector4d q =
      Storage(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 0.6, 0.8))));
  double* parameters[] = {q.data()};
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(parameters, 1e-6, &results);
  ExpectLocalJacobiansMatch(results, 1e-8);
}

}  // namespace
}  // namespace orpose
