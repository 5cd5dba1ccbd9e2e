#include "io/skeleton_io.h"
#include "sim/detector.h"

#include <random>

#include "core/heatmap.h"
#include "core/skeleton.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/rig.h"

namespace orpose::sim {
namespace {

Camera MakeCamera(const Eigen::Vector3d& center, const Eigen::Vector3d& target) {
  Camera camera;
  camera.name = "c";
  camera.center_in_world = center;
  camera.cam_from_world = *LookAtRotation(center, target);
  camera.fx = camera.fy = 1285.0;
  camera.cx = 959.5;
  camera.cy = 539.5;
  camera.width = 1920;
  camera.height = 1080;
  return camera;
}

TEST(GeometryTest, SegmentSegmentDistance) {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  // Crossing segments at right angles, 5 apart.
  EXPECT_NEAR(SegmentSegmentDistance(Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 0, 0),
                                     Eigen::Vector3d(0, -1, 5), Eigen::Vector3d(0, 1, 5)),
              5.0, 1e-12);
  // Closest points at end points.
  EXPECT_NEAR(SegmentSegmentDistance(o, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(4, 0, 0),
                                     Eigen::Vector3d(4, 3, 0)),
              3.0, 1e-12);
  // Parallel segments.
  EXPECT_NEAR(SegmentSegmentDistance(o, Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(2, 0, 1),
                                     Eigen::Vector3d(2, 0, 5)),
              2.0, 1e-12);
  // Degenerate (points).
  EXPECT_NEAR(SegmentSegmentDistance(o, o, Eigen::Vector3d(0, 3, 4), Eigen::Vector3d(0, 3, 4)),
              5.0, 1e-12);
}

TEST(OcclusionTest, CapsuleBetweenCameraAndJointOccludes) {
  // Joint 0 at the origin; a capsule (joints 1-2) crossing the line of sight 500 mm in front.
  Eigen::Matrix3Xd joints(3, 3);
  joints.col(0) = Eigen::Vector3d(0, 0, 0);
  joints.col(1) = Eigen::Vector3d(-300, 500, 0);
  joints.col(2) = Eigen::Vector3d(300, 500, 0);
  const std::vector<Capsule> capsules = {{1, 2, 60.0}};
  OcclusionOptions options;
  options.softness = 0.5;
  options.margin_mm = 40.0;
  const Eigen::Vector3d camera(0, 5000, 0);
  EXPECT_DOUBLE_EQ(OcclusionDegree(joints, 0, camera, capsules, options), 1.0);
  // From behind, the capsule is beyond the joint: visible.
  EXPECT_DOUBLE_EQ(OcclusionDegree(joints, 0, Eigen::Vector3d(0, -5000, 0), capsules, options),
                   0.0);
  // From the side the ray misses the capsule.
  EXPECT_DOUBLE_EQ(OcclusionDegree(joints, 0, Eigen::Vector3d(5000, 0, 0), capsules, options),
                   0.0);
  // A grazing ray: d = 45 mm from the axis, r = 60: degree (60 − 45) / (0.5 · 60) = 0.5.
  joints.col(1).z() = joints.col(2).z() = 45.0;
  EXPECT_NEAR(OcclusionDegree(joints, 0, camera, capsules, options), 0.5, 1e-2);
  // A capsule touching the joint never occludes it.
  const std::vector<Capsule> own = {{0, 1, 200.0}};
  EXPECT_DOUBLE_EQ(OcclusionDegree(joints, 0, camera, own, options), 0.0);
}

TEST(OcclusionTest, ArmBehindTorsoIsOccludedFromTheFrontOnly) {
  const absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok()) << skeleton.status();
  // A standing pose facing −Y; the right wrist tucked behind the back.
  Eigen::Matrix3Xd pose(3, skeleton->num_joints());
  auto set = [&](const char* name, double x, double y, double z) {
    const int j = skeleton->JointIndex(name);
    ASSERT_GE(j, 0) << name;
    pose.col(j) = Eigen::Vector3d(x, y, z);
  };
  set("root", 0, 0, 950);
  set("rhip", -100, 0, 900);
  set("rkne", -110, 0, 480);
  set("rank", -110, 30, 80);
  set("lhip", 100, 0, 900);
  set("lkne", 110, 0, 480);
  set("lank", 110, 30, 80);
  set("belly", 0, 0, 1100);
  set("neck", 0, 0, 1400);
  set("nose", 0, -20, 1580);
  set("lsho", 180, 0, 1420);
  set("lelb", 250, 0, 1150);
  set("lwri", 280, 0, 900);
  set("rsho", -180, 0, 1420);
  set("relb", -220, 80, 1180);
  set("rwri", 0, 130, 1050);  // behind the back (+Y)
  const std::vector<Capsule> capsules = BuildCapsules(*skeleton, OcclusionOptions());
  const int rwri = skeleton->JointIndex("rwri");
  const double front = OcclusionDegree(pose, rwri, Eigen::Vector3d(0, -5000, 1200), capsules,
                                       OcclusionOptions());
  const double back = OcclusionDegree(pose, rwri, Eigen::Vector3d(0, 5000, 1200), capsules,
                                      OcclusionOptions());
  EXPECT_GT(front, 0.5);
  EXPECT_EQ(back, 0.0);
  // The left wrist hangs free at the side: visible from the front.
  EXPECT_EQ(OcclusionDegree(pose, skeleton->JointIndex("lwri"), Eigen::Vector3d(0, -5000, 1200),
                            capsules, OcclusionOptions()),
            0.0);
}

TEST(MirrorTest, PairsLeftAndRight) {
  const absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok());
  const std::vector<int> mirror = MirrorJoints(*skeleton);
  EXPECT_EQ(mirror[skeleton->JointIndex("lwri")], skeleton->JointIndex("rwri"));
  EXPECT_EQ(mirror[skeleton->JointIndex("rhip")], skeleton->JointIndex("lhip"));
  EXPECT_EQ(mirror[skeleton->JointIndex("root")], -1);
  EXPECT_EQ(mirror[skeleton->JointIndex("nose")], -1);
}

TEST(CropTest, BoxAroundTheRootMapsToTheHeatmap) {
  const Camera camera = MakeCamera(Eigen::Vector3d(0, -5400, 1000), Eigen::Vector3d(0, 0, 1000));
  const Eigen::Matrix3Xd root = Eigen::Vector3d(0, 0, 1000);
  CropOptions options;
  options.mode = CropOptions::Mode::kRootBox;
  const Affine2d affine = CropAffine(camera, root, options, nullptr);
  // Horizontal box edges at ±1000 mm: u = 959.5 ± 1285 · 1000 / 5400.
  const double half = 1285.0 * 1000.0 / 5400.0;
  auto map = [&](double u, double v) { return Eigen::Vector2d(affine.leftCols<2>() * Eigen::Vector2d(u, v) + affine.col(2)); };
  EXPECT_NEAR(map(959.5 - half, 539.5).x(), -0.5, 1e-9);
  EXPECT_NEAR(map(959.5 + half, 539.5).x(), 63.5, 1e-9);
  // Vertical: the root sits 1100 of 2000 mm from the top.
  EXPECT_NEAR(map(959.5, 539.5).y(), -0.5 + 64.0 * 1100.0 / 2000.0, 1e-9);
  // Behind the camera: the whole image.
  const Eigen::Matrix3Xd behind = Eigen::Vector3d(0, -9000, 1000);
  const Affine2d fallback = CropAffine(camera, behind, options, nullptr);
  EXPECT_NEAR(fallback(0, 0), 64.0 / 1920.0, 1e-12);
}

TEST(DetectorModelTest, IdealBlobsPeakAtTheTruth) {
  const absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok());
  DetectorOptions options = DefaultDetectorOptions();
  options.ideal = true;
  const std::vector<Camera> cameras = {
      MakeCamera(Eigen::Vector3d(0, -5400, 2300), Eigen::Vector3d(0, 0, 1000)),
      MakeCamera(Eigen::Vector3d(5400, 0, 2300), Eigen::Vector3d(0, 0, 1000))};
  Eigen::Matrix3Xd pose(3, skeleton->num_joints());
  for (int j = 0; j < skeleton->num_joints(); ++j) {
    pose.col(j) = Eigen::Vector3d(37.0 * j - 300, 11.0 * j, 900 + 40.0 * (j % 5));
  }
  const DetectorModel model(*skeleton, options, CropOptions());
  std::mt19937_64 rng(3);
  const DetectorModel::Output output = model.Render(cameras, pose, Eigen::Matrix3Xd(), &rng);
  for (int v = 0; v < 2; ++v) {
    for (int j = 0; j < skeleton->num_joints(); ++j) {
      const HeatmapPeak peak = FindPeak(output.heatmaps, v, j);
      const Eigen::Vector2d truth = *cameras[v].Project(pose.col(j));
      // Within the quarter-pixel refinement's resolution (1 heatmap px ≈ 3.7 image px here).
      EXPECT_LT((peak.pixel_in_image - truth).norm(), 0.5 / output.heatmaps.heatmap_from_image(v)(0, 0));
      EXPECT_NEAR(peak.value, 1.0, 0.1);
    }
  }
}

TEST(DetectorModelTest, OccludedJointsGetWeakerBlobs) {
  const absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok());
  DetectorOptions options = DefaultDetectorOptions();
  options.clutter.blobs_per_map = 0.0;
  for (GroupDetectorOptions& g : options.groups) {
    g.wrong_visible = g.wrong_occluded = g.swap = 0.0;
  }
  // The pose of the occlusion test, wrist behind the back, seen from the front.
  Eigen::Matrix3Xd pose(3, skeleton->num_joints());
  const double coords[16][3] = {{0, 0, 950},    {-100, 0, 900},  {-110, 0, 480}, {-110, 30, 80},
                                {100, 0, 900},  {110, 0, 480},   {110, 30, 80},  {0, 0, 1100},
                                {0, 0, 1400},   {0, -20, 1580},  {180, 0, 1420}, {250, 0, 1150},
                                {280, 0, 900},  {-180, 0, 1420}, {-220, 80, 1180}, {0, 130, 1050}};
  for (int j = 0; j < 16; ++j) pose.col(j) = Eigen::Vector3d(coords[j][0], coords[j][1], coords[j][2]);
  const std::vector<Camera> cameras = {
      MakeCamera(Eigen::Vector3d(0, -5400, 1200), Eigen::Vector3d(0, 0, 1000))};
  const DetectorModel model(*skeleton, options, CropOptions());
  std::mt19937_64 rng(5);
  const DetectorModel::Output output = model.Render(cameras, pose, Eigen::Matrix3Xd(), &rng);
  const int rwri = skeleton->JointIndex("rwri"), lwri = skeleton->JointIndex("lwri");
  EXPECT_GT(output.occlusion(0, rwri), 0.5);
  EXPECT_EQ(output.occlusion(0, lwri), 0.0);
  const double occluded_peak = FindPeak(output.heatmaps, 0, rwri).value;
  const double visible_peak = FindPeak(output.heatmaps, 0, lwri).value;
  EXPECT_LT(occluded_peak, visible_peak - 0.2);
}

}  // namespace
}  // namespace orpose::sim
