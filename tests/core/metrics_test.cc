#include "core/metrics.h"

#include <cmath>

#include "Eigen/Geometry"
#include "gtest/gtest.h"
#include "io/skeleton_io.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

Skeleton TotalCapture() {
  absl::StatusOr<Skeleton> s = LoadSkeletonPreset("totalcapture16");
  EXPECT_TRUE(s.ok()) << s.status();
  return *s;
}

TEST(MetricsTest, GroupColumnsAreThePapersLayout) {
  EXPECT_EQ(kGroupColumns[0], "Hip");
  EXPECT_EQ(kGroupColumns[5], "Wrist");
  EXPECT_EQ(kGroupColumns[6], "Mean (Six)");
  EXPECT_EQ(kGroupColumns[7], "Others");
  EXPECT_EQ(kGroupColumns[8], "Mean (All)");
}

TEST(GroupMeanTest, AveragesPerGroup) {
  const Skeleton s = TotalCapture();
  GroupMean mean(s);
  mean.Add(s.JointIndex("rhip"), 10);
  mean.Add(s.JointIndex("lhip"), 20);
  mean.Add(s.JointIndex("rkne"), 30);
  mean.Add(s.JointIndex("lwri"), 60);
  mean.Add(s.JointIndex("root"), 1);
  mean.Add(s.JointIndex("nose"), 3);
  const GroupTable t = mean.Table();
  EXPECT_DOUBLE_EQ(t[0], 15);  // Hip
  EXPECT_DOUBLE_EQ(t[1], 30);  // Knee
  EXPECT_TRUE(std::isnan(t[2]));  // Ankle: nothing counted
  EXPECT_TRUE(std::isnan(t[3]));
  EXPECT_TRUE(std::isnan(t[4]));
  EXPECT_DOUBLE_EQ(t[5], 60);              // Wrist
  EXPECT_DOUBLE_EQ(t[6], (10 + 20 + 30 + 60) / 4.0);  // Mean (Six) over samples
  EXPECT_DOUBLE_EQ(t[7], 2);               // Others
  EXPECT_DOUBLE_EQ(t[8], (10 + 20 + 30 + 60 + 1 + 3) / 6.0);
}

TEST(ProcrustesTest, AnisotropicScalingHandComputed) {
  // Σ = diag(1, 0.5, 0), R = I, σ²_p = 2.5, s = 1.5 / 2.5 = 0.6: aligned = 0.6 · predicted.
  Eigen::Matrix3Xd truth(3, 4), predicted(3, 4);
  truth << 1, -1, 0, 0,  //
      0, 0, 1, -1,       //
      0, 0, 0, 0;
  predicted << 2, -2, 0, 0,  //
      0, 0, 1, -1,           //
      0, 0, 0, 0;
  const Eigen::Matrix3Xd aligned = ProcrustesAlign(predicted, truth);
  EXPECT_TRUE(aligned.isApprox(0.6 * predicted, 1e-12)) << aligned;
  Skeleton four;
  four.groups = {JointGroup::kHip, JointGroup::kHip, JointGroup::kOther, JointGroup::kOther};
  four.joint_names = {"a", "b", "c", "d"};
  PoseErrorAccumulator errors(four);
  errors.Add(predicted, truth);
  EXPECT_NEAR(errors.PaMpjpe()[0], 0.2, 1e-12);
  EXPECT_NEAR(errors.PaMpjpe()[7], 0.4, 1e-12);
  EXPECT_NEAR(errors.PaMpjpe()[8], 0.3, 1e-12);
  EXPECT_NEAR(errors.Mpjpe()[8], 0.5, 1e-12);  // errors 1, 1, 0, 0
}

TEST(ProcrustesTest, UndoesASimilarityExactly) {
  const Skeleton s = TotalCapture();
  const Eigen::Matrix3Xd truth = testing::StandingPose(s, Eigen::Vector3d(0, 0, 1000), 0.4);
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.2, -0.5, 1).normalized()).toRotationMatrix();
  const Eigen::Matrix3Xd predicted = ((1.3 * rotation) * truth).colwise() + Eigen::Vector3d(50, -20, 7);
  EXPECT_TRUE(ProcrustesAlign(predicted, truth).isApprox(truth, 1e-10));
}

TEST(ProcrustesTest, NeverReflects) {
  const Skeleton s = TotalCapture();
  const Eigen::Matrix3Xd truth = testing::StandingPose(s, Eigen::Vector3d(0, 0, 1000), 0.4);
  const Eigen::Matrix3Xd mirrored = Eigen::Vector3d(1, -1, 1).asDiagonal() * truth;
  const Eigen::Matrix3Xd aligned = ProcrustesAlign(mirrored, truth);
  // A reflection would fit exactly; a proper rotation cannot undo the mirror.
  EXPECT_GT((aligned - truth).colwise().norm().mean(), 10.0);
  // The map from `mirrored` to `aligned` is a rotation times a positive scale: det > 0.
  const Eigen::Matrix3Xd p = mirrored.colwise() - mirrored.rowwise().mean();
  const Eigen::Matrix3Xd a = aligned.colwise() - aligned.rowwise().mean();
  const Eigen::Matrix3d map = a * p.transpose() * (p * p.transpose()).inverse();
  EXPECT_GT(map.determinant(), 0.0);
}

TEST(PoseErrorAccumulatorTest, PerGroupErrorsHandComputed) {
  const Skeleton s = TotalCapture();
  const Eigen::Matrix3Xd truth = testing::StandingPose(s, Eigen::Vector3d(0, 0, 1000));
  Eigen::Matrix3Xd predicted = truth;
  // Per group a distinct error along x: hips 10, knees 20, ankles 30, shoulders 40, elbows 50,
  // wrists 60, others 5 (alternating sign so that the pose is not just translated).
  const double per_group[7] = {10, 20, 30, 40, 50, 60, 5};
  for (int j = 0; j < s.num_joints(); ++j) {
    predicted(0, j) += (j % 2 ? 1 : -1) * per_group[static_cast<int>(s.groups[j])];
  }
  PoseErrorAccumulator errors(s);
  errors.Add(predicted, truth);
  errors.Add(predicted, truth);
  EXPECT_EQ(errors.frames(), 2);
  const GroupTable t = errors.Mpjpe();
  for (int g = 0; g < 6; ++g) EXPECT_NEAR(t[g], per_group[g], 1e-9) << kGroupColumns[g];
  EXPECT_NEAR(t[6], 2 * (10 + 20 + 30 + 40 + 50 + 60) / 12.0, 1e-9);
  EXPECT_NEAR(t[7], 5, 1e-9);
  EXPECT_NEAR(t[8], (2 * (10 + 20 + 30 + 40 + 50 + 60) + 4 * 5) / 16.0, 1e-9);
  // PA-MPJPE can only be smaller on average.
  EXPECT_LT(errors.PaMpjpe()[8], t[8]);
}

TEST(PoseErrorAccumulatorTest, TranslationOnlyErrorHasZeroPaMpjpe) {
  const Skeleton s = TotalCapture();
  const Eigen::Matrix3Xd truth = testing::StandingPose(s, Eigen::Vector3d(0, 0, 1000), 1.0);
  PoseErrorAccumulator errors(s);
  errors.Add(truth.colwise() + Eigen::Vector3d(30, 40, 0), truth);
  for (int c = 0; c < 9; ++c) {
    EXPECT_NEAR(errors.Mpjpe()[c], 50.0, 1e-9);
    EXPECT_NEAR(errors.PaMpjpe()[c], 0.0, 1e-9);
  }
}

// One camera looking along +z with f = 100 px, c = (32, 32), a 64 × 64 image and an identity
// crop, so that heatmap px = image px and a point (X, Y, 1000) lands at (X/10 + 32, Y/10 + 32).
TEST(PckhAccumulatorTest, HandPlacedPeaks) {
  const Skeleton s = TotalCapture();
  Camera camera;
  camera.fx = camera.fy = 100;
  camera.cx = camera.cy = 32;
  camera.width = camera.height = 64;
  auto at_pixel = [](double u, double v) { return Eigen::Vector3d((u - 32) * 10, (v - 32) * 10, 1000); };
  // Every joint outside the image by default (not counted).
  Eigen::Matrix3Xd truth = at_pixel(100, 100).replicate(1, s.num_joints());
  HeatmapStack heatmaps(1, s.num_joints(), 64, 64);
  auto place = [&](const char* joint, Eigen::Vector2d truth_px, Eigen::Vector2d peak_px) {
    const int j = s.JointIndex(joint);
    truth.col(j) = at_pixel(truth_px.x(), truth_px.y());
    heatmaps.at(0, j, static_cast<int>(peak_px.y()), static_cast<int>(peak_px.x())) = 1.0f;
  };
  // Thresholds in px for a width of 64: 0.15 · 64 · t = 4.8, 1.6, 0.8.
  place("root", {10, 10}, {10, 10});  // error 0
  place("rhip", {20, 10}, {21, 10});  // error 1
  place("lhip", {30, 40}, {33, 40});  // error 3
  place("rkne", {40, 40}, {50, 40});  // error 10
  place("lkne", {20, 20}, {20, 20});
  truth.col(s.JointIndex("lkne")) = Eigen::Vector3d(0, 0, -1000);  // behind: not counted
  place("rank", {63.5, 20}, {63, 20});                              // just outside: not counted

  PckhAccumulator pckh(s);
  pckh.Add(heatmaps, {camera}, truth);
  const GroupTable half = pckh.Table(0), sixth = pckh.Table(1), twelfth = pckh.Table(2);
  EXPECT_DOUBLE_EQ(half[0], 100);  // Hip: both
  EXPECT_DOUBLE_EQ(half[1], 0);    // Knee: rkne only, missed
  EXPECT_TRUE(std::isnan(half[2]));
  EXPECT_NEAR(half[6], 200.0 / 3, 1e-9);
  EXPECT_DOUBLE_EQ(half[7], 100);
  EXPECT_DOUBLE_EQ(half[8], 75);
  EXPECT_DOUBLE_EQ(sixth[0], 50);
  EXPECT_NEAR(sixth[6], 100.0 / 3, 1e-9);
  EXPECT_DOUBLE_EQ(sixth[8], 50);
  EXPECT_DOUBLE_EQ(twelfth[0], 0);
  EXPECT_DOUBLE_EQ(twelfth[7], 100);
  EXPECT_DOUBLE_EQ(twelfth[8], 25);
}

TEST(PckhAccumulatorTest, ExactRenderedHeatmapsScoreFull) {
  const Skeleton s = TotalCapture();
  const std::vector<Camera> cameras = testing::RingCameras(4);
  const Eigen::Matrix3Xd truth = testing::StandingPose(s, Eigen::Vector3d(0, 0, 1000), 0.3);
  const Frame frame = testing::RenderFrame(s, cameras, truth);
  PckhAccumulator pckh(s);
  pckh.Add(frame.heatmaps, cameras, truth);
  for (int t = 0; t < 3; ++t) EXPECT_DOUBLE_EQ(pckh.Table(t)[8], 100.0) << kPckhThresholdNames[t];
}

}  // namespace
}  // namespace orpose
