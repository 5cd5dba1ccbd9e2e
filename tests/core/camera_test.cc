#include "core/camera.h"

#include <cmath>

#include "Eigen/Geometry"
#include "ceres/jet.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;

Camera SimpleCamera(Distortion distortion) {
  Camera camera;
  camera.name = "test";
  camera.fx = 1000.0;
  camera.fy = 1100.0;
  camera.cx = 500.0;
  camera.cy = 400.0;
  camera.width = 1000;
  camera.height = 800;
  camera.distortion = distortion;
  camera.k1 = 0.1;
  camera.k2 = 0.01;
  camera.k3 = 0.001;
  camera.p1 = 0.01;
  camera.p2 = 0.02;
  return camera;
}

// X = (100, 200, 1000): x = 0.1, y = 0.2, r² = 0.05,
// radial = 1 + 0.1·0.05 + 0.01·0.05² + 0.001·0.05³ = 1.005025125.
TEST(CameraTest, OpenCvProjectionMatchesHandComputedValue) {
  const Camera camera = SimpleCamera(Distortion::kOpenCv);
  // x' = 0.1·radial + 2·0.01·0.1·0.2 + 0.02·(0.05 + 2·0.01) = 0.1023025125
  // y' = 0.2·radial + 0.01·(0.05 + 2·0.04) + 2·0.02·0.1·0.2 = 0.203105025
  const std::optional<Eigen::Vector2d> pixel = camera.Project(Eigen::Vector3d(100, 200, 1000));
  ASSERT_TRUE(pixel.has_value());
  EXPECT_NEAR(pixel->x(), 1000.0 * 0.1023025125 + 500.0, 1e-9);
  EXPECT_NEAR(pixel->y(), 1100.0 * 0.203105025 + 400.0, 1e-9);
}

TEST(CameraTest, H36mProjectionMatchesHandComputedValue) {
  const Camera camera = SimpleCamera(Distortion::kH36m);
  // t = 0.01·0.2 + 0.02·0.1 = 0.004
  // x' = 0.1·(radial + t) + 0.02·0.05 = 0.1019025125
  // y' = 0.2·(radial + t) + 0.01·0.05 = 0.202305025
  const std::optional<Eigen::Vector2d> pixel = camera.Project(Eigen::Vector3d(100, 200, 1000));
  ASSERT_TRUE(pixel.has_value());
  EXPECT_NEAR(pixel->x(), 1000.0 * 0.1019025125 + 500.0, 1e-9);
  EXPECT_NEAR(pixel->y(), 1100.0 * 0.202305025 + 400.0, 1e-9);
}

TEST(CameraTest, TheTwoModelsDifferWhenTangentialTermsAreSet) {
  const Eigen::Vector3d point(100, 200, 1000);
  const Eigen::Vector2d a = *SimpleCamera(Distortion::kOpenCv).Project(point);
  const Eigen::Vector2d b = *SimpleCamera(Distortion::kH36m).Project(point);
  EXPECT_GT((a - b).norm(), 0.1);
}

TEST(CameraTest, ExtrinsicsFollowRTimesXMinusT) {
  Camera camera = SimpleCamera(Distortion::kNone);
  // 90° about z: cam_from_world maps world x to camera −y and world y to camera x.
  camera.cam_from_world << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  camera.center_in_world = Eigen::Vector3d(10, 20, -1000);
  // X − T = (200, −100, 1000), R (X − T) = (−100, −200, 1000).
  const Eigen::Vector3d point(210, -80, 0);
  EXPECT_TRUE(camera.PointInCam(point).isApprox(Eigen::Vector3d(-100, -200, 1000)));
  const Eigen::Vector2d pixel = *camera.Project(point);
  EXPECT_NEAR(pixel.x(), 1000.0 * -0.1 + 500.0, 1e-9);
  EXPECT_NEAR(pixel.y(), 1100.0 * -0.2 + 400.0, 1e-9);
}

TEST(CameraTest, PointsBehindTheCameraAreInvalid) {
  const Camera camera = SimpleCamera(Distortion::kOpenCv);
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(100, 200, -1000)).has_value());
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(0, 0, 0)).has_value());
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(0, 0, 0.5)).has_value());  // < kMinDepthMm
  EXPECT_TRUE(camera.Project(Eigen::Vector3d(0, 0, 1.0)).has_value());
  const double point[3] = {1.0, 2.0, -5.0};
  double pixel[2] = {-7.0, -8.0};
  EXPECT_FALSE(camera.ProjectToPixel(point, pixel));
  EXPECT_EQ(pixel[0], -7.0);  // untouched
  EXPECT_EQ(pixel[1], -8.0);
  const double nan_depth[3] = {0.0, 0.0, std::nan("")};
  EXPECT_FALSE(camera.ProjectToPixel(nan_depth, pixel));
}

TEST(CameraTest, IsInImageUsesPixelCentres) {
  const Camera camera = SimpleCamera(Distortion::kNone);
  EXPECT_TRUE(camera.IsInImage(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(camera.IsInImage(Eigen::Vector2d(999, 799)));
  EXPECT_FALSE(camera.IsInImage(Eigen::Vector2d(999.5, 10)));
  EXPECT_FALSE(camera.IsInImage(Eigen::Vector2d(10, -0.1)));
}

class UndistortTest : public ::testing::TestWithParam<Distortion> {};

TEST_P(UndistortTest, UndistortThenDistortRoundTrips) {
  const Camera camera = SimpleCamera(GetParam());
  for (double u = 0.0; u <= 1000.0; u += 125.0) {
    for (double v = 0.0; v <= 800.0; v += 100.0) {
      const Eigen::Vector2d pixel(u, v);
      const absl::StatusOr<Eigen::Vector2d> normalized = camera.TryUndistortPixel(pixel);
      ASSERT_TRUE(normalized.ok()) << normalized.status();
      const Eigen::Vector3d point_in_cam(normalized->x() * 2000.0, normalized->y() * 2000.0, 2000.0);
      const Eigen::Vector2d reprojected = *camera.Project(point_in_cam);  // R = I, T = 0
      EXPECT_NEAR(reprojected.x(), u, 1e-6);
      EXPECT_NEAR(reprojected.y(), v, 1e-6);
    }
  }
}

TEST_P(UndistortTest, DistortThenUndistortRoundTrips) {
  const Camera camera = SimpleCamera(GetParam());
  for (double x = -0.4; x <= 0.4; x += 0.1) {
    for (double y = -0.3; y <= 0.3; y += 0.1) {
      const Eigen::Vector2d pixel = *camera.Project(Eigen::Vector3d(x, y, 1.0) * 3000.0);
      const Eigen::Vector2d normalized = camera.UndistortPixel(pixel);
      EXPECT_NEAR(normalized.x(), x, 1e-9);
      EXPECT_NEAR(normalized.y(), y, 1e-9);
    }
  }
}

TEST_P(UndistortTest, DistortionJacobianMatchesNumericDerivative) {
  const Camera camera = SimpleCamera(GetParam());
  const double h = 1e-6;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(-0.3, 0.25)}) {
    const Eigen::Matrix2d jacobian = camera.DistortionJacobian(p.x(), p.y());
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d plus = p, minus = p;
      plus(c) += h;
      minus(c) -= h;
      Eigen::Vector2d d_plus, d_minus;
      camera.DistortNormalized(plus.x(), plus.y(), &d_plus.x(), &d_plus.y());
      camera.DistortNormalized(minus.x(), minus.y(), &d_minus.x(), &d_minus.y());
      const Eigen::Vector2d numeric = (d_plus - d_minus) / (2 * h);
      EXPECT_NEAR(jacobian(0, c), numeric.x(), 1e-7);
      EXPECT_NEAR(jacobian(1, c), numeric.y(), 1e-7);
    }
  }
}

TEST_P(UndistortTest, RayDirectionPointsAtTheProjectedPoint) {
  Camera camera = SimpleCamera(GetParam());
  camera.cam_from_world =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  camera.center_in_world = Eigen::Vector3d(100, -2000, 1500);
  const Eigen::Vector3d point =
      camera.center_in_world + camera.cam_from_world.transpose() * Eigen::Vector3d(300, -200, 2500);
  const Eigen::Vector2d pixel = *camera.Project(point);
  const Eigen::Vector3d ray = camera.RayDirectionInWorld(pixel);
  EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
  EXPECT_TRUE(ray.isApprox((point - camera.center_in_world).normalized(), 1e-9))
      << ray.transpose();
}

INSTANTIATE_TEST_SUITE_P(Models, UndistortTest,
                         ::testing::Values(Distortion::kNone, Distortion::kOpenCv,
                                           Distortion::kH36m),
                         [](const auto& info) { return std::string(DistortionName(info.param)); });

TEST_P(UndistortTest, TemplatedProjectionWorksWithJets) {
  Camera camera = SimpleCamera(GetParam());
  camera.cam_from_world = Eigen::AngleAxisd(0.2, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  camera.center_in_world = Eigen::Vector3d(-50, 30, -900);
  using Jet = ceres::Jet<double, 3>;
  const Eigen::Vector3d point(120, -80, 1400);
  Jet point_jet[3], pixel_jet[2];
  for (int i = 0; i < 3; ++i) point_jet[i] = Jet(point(i), i);
  ASSERT_TRUE(camera.ProjectToPixel(point_jet, pixel_jet));
  const Eigen::Vector2d pixel = *camera.Project(point);
  EXPECT_NEAR(pixel_jet[0].a, pixel.x(), 1e-9);
  EXPECT_NEAR(pixel_jet[1].a, pixel.y(), 1e-9);
  const double h = 1e-4;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d plus = point, minus = point;
    plus(i) += h;
    minus(i) -= h;
    const Eigen::Vector2d numeric = (*camera.Project(plus) - *camera.Project(minus)) / (2 * h);
    EXPECT_NEAR(pixel_jet[0].v(i), numeric.x(), 1e-6);
    EXPECT_NEAR(pixel_jet[1].v(i), numeric.y(), 1e-6);
  }
}

TEST(CameraTest, UndistortionFailsClearlyBeyondTheInvertibleRange) {
  // r' = r (1 − 0.5 r²) peaks at r' ≈ 0.544: a distorted radius of 0.8 has no preimage.
  Camera camera = SimpleCamera(Distortion::kOpenCv);
  camera.k1 = -0.5;
  camera.k2 = camera.k3 = camera.p1 = camera.p2 = 0.0;
  const Eigen::Vector2d pixel(500.0 + 1000.0 * 0.8, 400.0);
  const absl::StatusOr<Eigen::Vector2d> result = camera.TryUndistortPixel(pixel);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("did not converge"));
  EXPECT_THAT(result.status().message(), HasSubstr("camera 'test'"));
  EXPECT_TRUE(camera.UndistortPixel(pixel).hasNaN());
  EXPECT_TRUE(camera.RayDirectionInWorld(pixel).hasNaN());
  EXPECT_FALSE(camera.TryUndistortPixel(Eigen::Vector2d(std::nan(""), 1.0)).ok());
}

TEST(CameraTest, ValidateRejectsBadCameras) {
  EXPECT_TRUE(SimpleCamera(Distortion::kOpenCv).Validate().ok());
  Camera c = SimpleCamera(Distortion::kNone);
  c.cam_from_world(0, 0) = 1.1;
  EXPECT_THAT(c.Validate().message(), HasSubstr("orthonormal"));
  c = SimpleCamera(Distortion::kNone);
  c.cam_from_world = Eigen::Vector3d(1, 1, -1).asDiagonal();
  EXPECT_THAT(c.Validate().message(), HasSubstr("det +1"));
  c = SimpleCamera(Distortion::kNone);
  c.fx = 0.0;
  EXPECT_THAT(c.Validate().message(), HasSubstr("fx"));
  c = SimpleCamera(Distortion::kNone);
  c.width = 0;
  EXPECT_THAT(c.Validate().message(), HasSubstr("image size"));
  c = SimpleCamera(Distortion::kNone);
  c.k2 = std::nan("");
  EXPECT_THAT(c.Validate().message(), HasSubstr("finite"));
  EXPECT_EQ(c.Validate().code(), absl::StatusCode::kInvalidArgument);
}

TEST(CameraTest, ParsesDistortionNames) {
  for (Distortion d : {Distortion::kNone, Distortion::kOpenCv, Distortion::kH36m}) {
    const absl::StatusOr<Distortion> parsed = ParseDistortion(DistortionName(d));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, d);
  }
  const absl::StatusOr<Distortion> bad = ParseDistortion("fisheye");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("'fisheye'"));
  EXPECT_THAT(bad.status().message(), HasSubstr("opencv"));
}

}  // namespace
}  // namespace orpose
