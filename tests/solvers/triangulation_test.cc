#include "io/skeleton_io.h"
#include "solvers/triangulation.h"

#include <cmath>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

Skeleton TotalCapture() {
  absl::StatusOr<Skeleton> s = LoadSkeletonPreset("totalcapture16");
  EXPECT_TRUE(s.ok()) << s.status();
  return *s;
}

std::vector<Camera> DistortedRing(int views) {
  std::vector<Camera> cameras = testing::RingCameras(views);
  for (int v = 0; v < views; ++v) {
    cameras[v].distortion = v % 2 ? Distortion::kH36m : Distortion::kOpenCv;
    cameras[v].k1 = -0.2 + 0.05 * v;
    cameras[v].k2 = 0.1;
    cameras[v].k3 = -0.01;
    cameras[v].p1 = 0.001 * v;
    cameras[v].p2 = -0.002;
  }
  return cameras;
}

std::vector<Observation2D> ExactObservations(const std::vector<Camera>& cameras,
                                             const Eigen::Vector3d& point) {
  std::vector<Observation2D> observations;
  for (int v = 0; v < static_cast<int>(cameras.size()); ++v) {
    observations.push_back(Observation2D{v, *cameras[v].Project(point), 1.0 + 0.1 * v});
  }
  return observations;
}

TEST(TriangulateDltTest, ExactObservationsThroughDistortedCameras) {
  const std::vector<Camera> cameras = DistortedRing(4);
  for (const Eigen::Vector3d& point :
       {Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(350, -420, 1700), Eigen::Vector3d(-800, 100, 50)}) {
    const absl::StatusOr<Eigen::Vector3d> result = TriangulateDlt(cameras, ExactObservations(cameras, point));
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_LT((*result - point).norm(), 1e-6) << result->transpose();
  }
}

TEST(TriangulateDltTest, ZeroWeightViewsAreIgnored) {
  const std::vector<Camera> cameras = testing::RingCameras(3);
  const Eigen::Vector3d point(100, 200, 900);
  std::vector<Observation2D> observations = ExactObservations(cameras, point);
  observations[2].pixel += Eigen::Vector2d(300, 0);
  observations[2].weight = 0.0;
  const absl::StatusOr<Eigen::Vector3d> result = TriangulateDlt(cameras, observations);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_LT((*result - point).norm(), 1e-6);
}

TEST(TriangulateDltTest, FewerThanTwoViewsIsAClearError) {
  const std::vector<Camera> cameras = testing::RingCameras(3);
  std::vector<Observation2D> observations = ExactObservations(cameras, Eigen::Vector3d(0, 0, 1000));
  observations[1].weight = observations[2].weight = 0.0;
  for (const std::vector<Observation2D>& case_observations :
       {observations, std::vector<Observation2D>{}}) {
    const absl::StatusOr<Eigen::Vector3d> dlt = TriangulateDlt(cameras, case_observations);
    ASSERT_FALSE(dlt.ok());
    EXPECT_EQ(dlt.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(dlt.status().message(), HasSubstr("fewer than two views"));
    const absl::StatusOr<TriangulatedPoint> robust =
        TriangulateRobust(cameras, case_observations, RobustTriangulationOptions());
    ASSERT_FALSE(robust.ok());
    EXPECT_THAT(robust.status().message(), HasSubstr("fewer than two views"));
  }
}

TEST(TriangulateDltTest, BadInputIsAnError) {
  const std::vector<Camera> cameras = testing::RingCameras(2);
  std::vector<Observation2D> observations = ExactObservations(cameras, Eigen::Vector3d(0, 0, 1000));
  observations[1].view = 5;
  EXPECT_THAT(TriangulateDlt(cameras, observations).status().message(), HasSubstr("view 5"));
  observations[1].view = 1;
  observations[1].weight = -1.0;
  EXPECT_THAT(TriangulateDlt(cameras, observations).status().message(), HasSubstr("weight"));
  observations[1].weight = 1.0;
  observations[1].pixel.x() = std::nan("");
  EXPECT_FALSE(TriangulateDlt(cameras, observations).ok());
  RobustTriangulationOptions options;
  options.inlier_threshold_px = 0.0;
  EXPECT_THAT(TriangulateRobust(cameras, observations, options).status().message(),
              HasSubstr("inlier_threshold_px"));
}

TEST(TriangulateDltTest, PointBehindTheCamerasIsAnError) {
  // Two cameras looking along +z, 1000 mm apart; rays whose intersection is at z = −2000.
  std::vector<Camera> cameras(2);
  for (Camera& c : cameras) {
    c.fx = c.fy = 1000;
    c.cx = c.cy = 500;
    c.width = c.height = 1000;
  }
  cameras[1].center_in_world = Eigen::Vector3d(1000, 0, 0);
  const std::vector<Observation2D> observations = {{0, Eigen::Vector2d(500, 500), 1.0},
                                                   {1, Eigen::Vector2d(1000, 500), 1.0}};
  const absl::StatusOr<Eigen::Vector3d> result = TriangulateDlt(cameras, observations);
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(result.status().message(), HasSubstr("behind camera"));
}

TEST(TriangulateDltTest, ParallelRaysAreAnError) {
  std::vector<Camera> cameras(2);
  for (Camera& c : cameras) {
    c.fx = c.fy = 1000;
    c.cx = c.cy = 500;
    c.width = c.height = 1000;
  }
  cameras[1].center_in_world = Eigen::Vector3d(1000, 0, 0);
  const std::vector<Observation2D> observations = {{0, Eigen::Vector2d(500, 500), 1.0},
                                                   {1, Eigen::Vector2d(500, 500), 1.0}};
  const absl::StatusOr<Eigen::Vector3d> result = TriangulateDlt(cameras, observations);
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(result.status().message(), HasSubstr("parallel"));
}

TEST(TriangulateRobustTest, RejectsOneWrongView) {
  const std::vector<Camera> cameras = DistortedRing(5);
  const Eigen::Vector3d point(120, -60, 1300);
  std::vector<Observation2D> observations = ExactObservations(cameras, point);
  observations[3].pixel += Eigen::Vector2d(-150, 90);
  observations[3].weight = 5.0;  // confidently wrong
  const absl::StatusOr<TriangulatedPoint> result =
      TriangulateRobust(cameras, observations, RobustTriangulationOptions());
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_LT((result->point_in_world - point).norm(), 1e-6);
  EXPECT_THAT(result->inlier_views, ElementsAre(0, 1, 2, 4));
  EXPECT_LT(result->mean_reprojection_error_px, 1e-6);
  // Plain DLT is pulled away by the wrong view.
  EXPECT_GT((*TriangulateDlt(cameras, observations) - point).norm(), 20.0);
}

// Mean per-joint error of robust triangulation of the heatmap peaks.
double HeatmapMpjpe(const Skeleton& skeleton, const std::vector<Camera>& cameras,
                    const Frame& frame, std::vector<std::vector<int>>* inliers,
                    PeakRefinement refinement = PeakRefinement::kQuarterPixel) {
  double sum = 0.0;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const absl::StatusOr<TriangulatedPoint> point = TriangulateRobust(
        cameras, PeakObservations(frame.heatmaps, j, refinement), RobustTriangulationOptions());
    EXPECT_TRUE(point.ok()) << point.status();
    if (!point.ok()) return INFINITY;
    sum += (point->point_in_world - frame.ground_truth->col(j)).norm();
    if (inliers) inliers->push_back(point->inlier_views);
  }
  return sum / skeleton.num_joints();
}

// Heatmap size and peak refinement: the quarter-pixel rule leaves up to ±1/4 px per axis
// (2000 mm / 64 px / 4 ≈ 8 mm per view at 64 px; about 5.6 mm MPJPE with four views), so it
// needs a finer map than the Gaussian fit, which is exact for these blobs.
struct HeatmapCase {
  const char* name;
  int heatmap_size;
  PeakRefinement refinement;
  double bound_mm;
};

class TriangulateHeatmapsTest : public ::testing::TestWithParam<HeatmapCase> {};

TEST_P(TriangulateHeatmapsTest, NoiseFreeGaussianHeatmaps) {
  const Skeleton s = TotalCapture();
  const std::vector<Camera> cameras = testing::RingCameras(4);
  for (int k = 0; k < 5; ++k) {
    const Eigen::Matrix3Xd truth =
        testing::StandingPose(s, Eigen::Vector3d(200 - 70 * k, -150 + 40 * k, 1000), 0.9 * k);
    const Frame frame = testing::RenderFrame(s, cameras, truth, GetParam().heatmap_size);
    const double mpjpe = HeatmapMpjpe(s, cameras, frame, nullptr, GetParam().refinement);
    EXPECT_LT(mpjpe, GetParam().bound_mm) << "pose " << k;
  }
}

TEST_P(TriangulateHeatmapsTest, OneViewWithWrongPeaksIsRejected) {
  const Skeleton s = TotalCapture();
  const std::vector<Camera> cameras = testing::RingCameras(4);
  const Eigen::Matrix3Xd truth = testing::StandingPose(s, Eigen::Vector3d(0, 0, 1000), 0.5);
  const int size = GetParam().heatmap_size;
  Frame frame = testing::RenderFrame(s, cameras, truth, size);
  // View 2: every joint's map replaced by one blob at another joint's place, shifted.
  const int wrong = 2;
  std::fill(frame.heatmaps.map(wrong, 0), frame.heatmaps.map(wrong, 0) + s.num_joints() * size * size,
            0.0f);
  for (int j = 0; j < s.num_joints(); ++j) {
    const Eigen::Vector2d wrong_pixel = *cameras[wrong].Project(truth.col((j + 5) % s.num_joints()));
    testing::AddBlob(wrong_pixel + Eigen::Vector2d(40, 0), 2.0, 1.0, wrong, j, &frame.heatmaps);
  }
  std::vector<std::vector<int>> inliers;
  EXPECT_LT(HeatmapMpjpe(s, cameras, frame, &inliers, GetParam().refinement), GetParam().bound_mm);
  for (const std::vector<int>& views : inliers) EXPECT_THAT(views, ElementsAre(0, 1, 3));
}

INSTANTIATE_TEST_SUITE_P(
    Peaks, TriangulateHeatmapsTest,
    ::testing::Values(HeatmapCase{"QuarterPixel128", 128, PeakRefinement::kQuarterPixel, 5.0},
                      HeatmapCase{"Gaussian64", 64, PeakRefinement::kGaussian, 0.5}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(TriangulatePeaksTest, AJointSeenByOneViewOnlyIsAClearError) {
  const Skeleton s = TotalCapture();
  const std::vector<Camera> cameras = testing::RingCameras(3);
  const Eigen::Matrix3Xd truth = testing::StandingPose(s, Eigen::Vector3d(0, 0, 1000));
  Frame frame = testing::RenderFrame(s, cameras, truth);
  const int joint = s.JointIndex("lwri");
  for (int v : {0, 2}) std::fill(frame.heatmaps.map(v, joint), frame.heatmaps.map(v, joint) + 64 * 64, 0.0f);
  const std::vector<Observation2D> observations = PeakObservations(frame.heatmaps, joint);
  ASSERT_EQ(observations.size(), 1u);
  EXPECT_EQ(observations[0].view, 1);
  EXPECT_NEAR(observations[0].weight, 1.0, 0.1);
  const absl::StatusOr<TriangulatedPoint> result =
      TriangulateRobust(cameras, observations, RobustTriangulationOptions());
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(result.status().message(), HasSubstr("fewer than two views see the point (1 observation"));
}

}  // namespace
}  // namespace orpose
