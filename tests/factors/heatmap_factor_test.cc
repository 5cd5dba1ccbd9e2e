#include "factors/heatmap_factor.h"

#include <cmath>
#include <memory>
#include <vector>

#include "ceres/gradient_checker.h"
#include "gtest/gtest.h"

namespace orpose {
namespace {

// A camera at the origin looking along +Z: pixel = (0.1 X, 0.1 Y) for a point at Z = 1000.
Camera SimpleCamera(Distortion distortion = Distortion::kNone) {
  Camera camera;
  camera.fx = camera.fy = 100.0;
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

// heatmap = image + (16, 16).
Affine2d ShiftAffine() {
  Affine2d affine;
  affine << 1, 0, 16, 0, 1, 16;
  return affine;
}

constexpr int kSize = 32;

// A Gaussian blob of peak 0.8, σ = 2 px, centred at heatmap pixel (20, 12).
std::vector<float> BlobMap() {
  std::vector<float> map(kSize * kSize);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const double d2 = (x - 20.0) * (x - 20.0) + (y - 12.0) * (y - 12.0);
      map[y * kSize + x] = static_cast<float>(0.8 * std::exp(-d2 / 8.0));
    }
  }
  return map;
}

double Evaluate(const ceres::CostFunction& cost, const double* point, double* jacobian = nullptr) {
  double residual = 0.0;
  const double* parameters[] = {point};
  double* jacobians[] = {jacobian};
  EXPECT_TRUE(cost.Evaluate(parameters, &residual, jacobian ? jacobians : nullptr));
  return residual;
}

bool JacobianMatchesNumeric(const ceres::CostFunction& cost, double* point, double tolerance,
                            std::string* log) {
  // The bicubic interpolant is piecewise cubic (C¹ across pixel cells): Ridders' extrapolation,
  // which GradientChecker uses, must start inside one cell or it averages across cell borders.
  ceres::NumericDiffOptions numeric_options;
  numeric_options.ridders_relative_initial_step_size = 1e-4;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, numeric_options);
  ceres::GradientChecker::ProbeResults results;
  double* parameters[] = {point};
  const bool ok = checker.Probe(parameters, tolerance, &results);
  *log = results.error_log;
  return ok;
}

TEST(HeatmapInterpolatorTest, MatchesTheMapAtPixelCentresAndIsZeroOutside) {
  const std::vector<float> map = BlobMap();
  const HeatmapInterpolator heatmap(map.data(), kSize, kSize, ShiftAffine());
  EXPECT_NEAR(heatmap.max_value(), 0.8, 1e-6);
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{20, 12}, {0, 0}, {31, 5}, {17, 14}}) {
    EXPECT_NEAR(heatmap.Sample(double(x), double(y)), map[y * kSize + x], 1e-6) << x << "," << y;
  }
  EXPECT_EQ(heatmap.Sample(-2.5, 10.0), 0.0);
  EXPECT_EQ(heatmap.Sample(10.0, kSize + 1.5), 0.0);
  EXPECT_EQ(heatmap.Sample(500.0, -300.0), 0.0);
}

TEST(HeatmapInterpolatorTest, NonFiniteValuesReadAsZero) {
  std::vector<float> map = BlobMap();
  map[3 * kSize + 4] = std::numeric_limits<float>::quiet_NaN();
  const HeatmapInterpolator heatmap(map.data(), kSize, kSize, ShiftAffine());
  EXPECT_EQ(heatmap.Sample(4.0, 3.0), 0.0);
  EXPECT_TRUE(std::isfinite(heatmap.Sample(4.3, 3.2)));
}

TEST(HeatmapFactorTest, ZeroAtTheMapsMaximum) {
  const std::vector<float> map = BlobMap();
  const HeatmapInterpolator heatmap(map.data(), kSize, kSize, ShiftAffine());
  const Camera camera = SimpleCamera();
  std::unique_ptr<ceres::CostFunction> cost(HeatmapFactor::Create(&camera, &heatmap));
  // (40, −40, 1000) → image (4, −4) → heatmap (20, 12), the blob's centre.
  const double truth[3] = {40.0, -40.0, 1000.0};
  double jacobian[3];
  EXPECT_NEAR(Evaluate(*cost, truth, jacobian), 0.0, 1e-9);
  for (double g : jacobian) EXPECT_NEAR(g, 0.0, 1e-6);
}

TEST(HeatmapFactorTest, HandComputedValueAtAPixelCentre) {
  const std::vector<float> map = BlobMap();
  const HeatmapInterpolator heatmap(map.data(), kSize, kSize, ShiftAffine());
  const Camera camera = SimpleCamera();
  const double floor = 1e-3;
  std::unique_ptr<ceres::CostFunction> cost(HeatmapFactor::Create(&camera, &heatmap, floor));
  // (60, −30, 1000) → image (6, −3) → heatmap (22, 13): d² = 5 px² from the centre.
  const double point[3] = {60.0, -30.0, 1000.0};
  const double h = map[13 * kSize + 22];
  const double h_max = map[12 * kSize + 20];
  const double epsilon = floor * h_max;
  const double u = -2.0 * std::log((h + epsilon) / (h_max + epsilon));
  const double expected = std::sqrt(u + HeatmapFactor::kDelta) - std::sqrt(HeatmapFactor::kDelta);
  EXPECT_NEAR(Evaluate(*cost, point), expected, 1e-6);
  // For the Gaussian, r ≈ d / σ = sqrt(5) / 2.
  EXPECT_NEAR(expected, std::sqrt(5.0) / 2.0, 0.02);
}

TEST(HeatmapFactorTest, JacobianMatchesNumericDifferentiation) {
  const std::vector<float> map = BlobMap();
  const HeatmapInterpolator heatmap(map.data(), kSize, kSize, ShiftAffine());
  for (const Distortion distortion : {Distortion::kNone, Distortion::kOpenCv, Distortion::kH36m}) {
    const Camera camera = SimpleCamera(distortion);
    std::unique_ptr<ceres::CostFunction> cost(HeatmapFactor::Create(&camera, &heatmap));
    for (const Eigen::Vector3d& start :
         {Eigen::Vector3d(47.3, -33.1, 1000.0), Eigen::Vector3d(20.7, -71.9, 1100.0),
          Eigen::Vector3d(80.2, -5.3, 950.0)}) {
      Eigen::Vector3d point = start;
      std::string log;
      EXPECT_TRUE(JacobianMatchesNumeric(*cost, point.data(), 1e-5, &log))
          << DistortionName(distortion) << " at " << start.transpose() << "\n" << log;
    }
  }
}

TEST(HeatmapFactorTest, OutsideTheHeatmapGivesTheBoundWithZeroJacobian) {
  const std::vector<float> map = BlobMap();
  const HeatmapInterpolator heatmap(map.data(), kSize, kSize, ShiftAffine());
  const Camera camera = SimpleCamera();
  HeatmapFactor factor(&camera, &heatmap);
  std::unique_ptr<ceres::CostFunction> cost(HeatmapFactor::Create(&camera, &heatmap));
  // Image (50, 50) → heatmap (66, 66): beyond the 32 × 32 map.
  const double outside[3] = {500.0, 500.0, 1000.0};
  double jacobian[3];
  EXPECT_NEAR(Evaluate(*cost, outside, jacobian), factor.bound(), 1e-9);
  for (double g : jacobian) EXPECT_EQ(g, 0.0);
  EXPECT_NEAR(factor.bound(), std::sqrt(-2.0 * std::log(1e-3 / 1.001) + 1e-4) - 1e-2, 1e-9);
}

TEST(HeatmapFactorTest, BehindTheCameraGivesTheBoundWithZeroJacobian) {
  const std::vector<float> map = BlobMap();
  const HeatmapInterpolator heatmap(map.data(), kSize, kSize, ShiftAffine());
  const Camera camera = SimpleCamera();
  HeatmapFactor factor(&camera, &heatmap);
  std::unique_ptr<ceres::CostFunction> cost(HeatmapFactor::Create(&camera, &heatmap));
  // Mirror image of the blob's centre through the camera: would hit the peak if not rejected.
  const double behind[3] = {-40.0, 40.0, -1000.0};
  double jacobian[3];
  EXPECT_NEAR(Evaluate(*cost, behind, jacobian), factor.bound(), 1e-9);
  for (double g : jacobian) EXPECT_EQ(g, 0.0);
}

TEST(HeatmapFactorTest, ResidualGrowsAwayFromThePeakAndStaysBounded) {
  const std::vector<float> map = BlobMap();
  const HeatmapInterpolator heatmap(map.data(), kSize, kSize, ShiftAffine());
  const Camera camera = SimpleCamera();
  HeatmapFactor factor(&camera, &heatmap);
  std::unique_ptr<ceres::CostFunction> cost(HeatmapFactor::Create(&camera, &heatmap));
  double previous = -1.0;
  for (double dx = 0.0; dx <= 100.0; dx += 5.0) {  // 0.5 heatmap px steps along x
    const double point[3] = {40.0 + dx, -40.0, 1000.0};
    const double r = Evaluate(*cost, point);
    EXPECT_GE(r, previous - 1e-3) << dx;  // bicubic ripples in the far tail are ~1e-5
    EXPECT_LE(r, factor.bound() + 1e-9) << dx;
    previous = r;
  }
}

// A blob of peak 0.8, σ = 2 px centred half a pixel below the map's last row (y = 31.5).
std::vector<float> CutBlobMap() {
  std::vector<float> map(kSize * kSize);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const double d2 = (x - 20.0) * (x - 20.0) + (y - 31.5) * (y - 31.5);
      map[y * kSize + x] = static_cast<float>(0.8 * std::exp(-d2 / 8.0));
    }
  }
  return map;
}

TEST(HeatmapInterpolatorTest, ExtrapolationContinuesABlobCutByTheBorder) {
  const std::vector<float> map = CutBlobMap();
  const HeatmapInterpolator zero(map.data(), kSize, kSize, ShiftAffine(), HeatmapOutside::kZero);
  const HeatmapInterpolator extended(map.data(), kSize, kSize, ShiftAffine(),
                                     HeatmapOutside::kExtrapolate);
  // Inside the map both read the samples.
  EXPECT_NEAR(extended.Sample(20.0, 30.0), map[30 * kSize + 20], 1e-6);
  EXPECT_NEAR(extended.max_value(), zero.max_value(), 0.0);
  // Beyond the border the Gaussian continues (exact for a Gaussian up to float rounding).
  EXPECT_NEAR(extended.Sample(20.0, 33.0), 0.8 * std::exp(-1.5 * 1.5 / 8.0), 1e-3);
  EXPECT_EQ(zero.Sample(20.0, 33.0), 0.0);
  // The surface's maximum is the blob's amplitude, not the cut edge's value.
  EXPECT_NEAR(extended.peak_value(), 0.8, 0.01);
  // Far outside the band both are 0.
  EXPECT_EQ(extended.Sample(20.0, kSize + 12.0), 0.0);
  EXPECT_EQ(extended.Sample(-15.0, 5.0), 0.0);
}

TEST(HeatmapFactorTest, ExtrapolationRemovesTheBiasOfACutBlob) {
  const std::vector<float> map = CutBlobMap();
  const HeatmapInterpolator zero(map.data(), kSize, kSize, ShiftAffine(), HeatmapOutside::kZero);
  const HeatmapInterpolator extended(map.data(), kSize, kSize, ShiftAffine(),
                                     HeatmapOutside::kExtrapolate);
  const Camera camera = SimpleCamera();
  // (40, 155, 1000) → image (4, 15.5) → heatmap (20, 31.5), the cut blob's centre.
  const double truth[3] = {40.0, 155.0, 1000.0};
  std::unique_ptr<ceres::CostFunction> extended_cost(HeatmapFactor::Create(&camera, &extended));
  std::unique_ptr<ceres::CostFunction> zero_cost(HeatmapFactor::Create(&camera, &zero));
  double extended_jacobian[3], zero_jacobian[3];
  const double extended_residual = Evaluate(*extended_cost, truth, extended_jacobian);
  const double zero_residual = Evaluate(*zero_cost, truth, zero_jacobian);
  EXPECT_LT(std::abs(extended_residual), 0.05);
  EXPECT_GT(zero_residual, 0.2);  // zero padding pulls the optimum inside the map
  std::string log;
  Eigen::Vector3d point(43.0, 152.0, 1000.0);  // heatmap (20.3, 31.2): inside one cell
  EXPECT_TRUE(JacobianMatchesNumeric(*extended_cost, point.data(), 1e-5, &log)) << log;
}

}  // namespace
}  // namespace orpose
