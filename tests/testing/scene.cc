#include "tests/testing/scene.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "Eigen/Geometry"
#include "absl/strings/str_cat.h"
#include "core/imu.h"
#include "io/skeleton_io.h"

namespace orpose::testing {
namespace {

// Rest offsets from the root (body frame: x forward, y left, z up), mm.
const std::map<std::string, Eigen::Vector3d>& RestOffsets() {
  static const auto* offsets = new std::map<std::string, Eigen::Vector3d>{
      {"root", {0, 0, 0}},          {"rhip", {0, -120, -30}},    {"rkne", {15, -125, -470}},
      {"rank", {0, -125, -880}},    {"lhip", {0, 120, -30}},     {"lkne", {15, 125, -470}},
      {"lank", {0, 125, -880}},     {"belly", {10, 0, 220}},     {"neck", {0, 0, 520}},
      {"nose", {80, 0, 660}},       {"head", {20, 0, 790}},      {"lsho", {0, 180, 500}},
      {"lelb", {0, 250, 230}},      {"lwri", {60, 290, -10}},    {"rsho", {0, -180, 500}},
      {"relb", {0, -250, 230}},     {"rwri", {60, -290, -10}},
  };
  return *offsets;
}

// Rotates the listed joints about `pivot` by `angle` around the body's lateral (y) axis.
void Swing(const Skeleton& skeleton, const std::vector<std::string>& names, const std::string& pivot,
           double angle, Eigen::Matrix3Xd* joints) {
  const int p = skeleton.JointIndex(pivot);
  if (p < 0) return;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (const std::string& name : names) {
    const int j = skeleton.JointIndex(name);
    if (j < 0) continue;
    joints->col(j) = joints->col(p) + rotation * (joints->col(j) - joints->col(p));
  }
}

}  // namespace

std::vector<Camera> RingCameras(int num_views, double radius_mm) {
  std::vector<Camera> cameras;
  const Eigen::Vector3d target(0.0, 0.0, 1000.0);
  for (int i = 0; i < num_views; ++i) {
    const double angle = 2.0 * M_PI * i / num_views;
    Camera camera;
    camera.name = absl::StrCat("cam", i + 1);
    camera.center_in_world = Eigen::Vector3d(radius_mm * std::cos(angle), radius_mm * std::sin(angle), 2300.0);
    // Rows of cam_from_world: the camera's x (right), y (down), z (forward) axes in the world.
    const Eigen::Vector3d z = (target - camera.center_in_world).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d y = z.cross(x);
    camera.cam_from_world.row(0) = x.transpose();
    camera.cam_from_world.row(1) = y.transpose();
    camera.cam_from_world.row(2) = z.transpose();
    camera.fx = camera.fy = 1285.0;
    camera.cx = 960.0;
    camera.cy = 540.0;
    camera.width = 1920;
    camera.height = 1080;
    cameras.push_back(camera);
  }
  return cameras;
}

Eigen::Matrix3Xd StandingPose(const Skeleton& skeleton, const Eigen::Vector3d& root_in_world,
                              double phase) {
  const int num_joints = skeleton.num_joints();
  Eigen::Matrix3Xd joints(3, num_joints);
  // Rest pose by name; a joint of unknown name sits 100 mm above its parent.
  std::vector<bool> placed(num_joints, false);
  for (int j = 0; j < num_joints; ++j) {
    const auto it = RestOffsets().find(skeleton.joint_names[j]);
    if (it != RestOffsets().end()) {
      joints.col(j) = it->second;
      placed[j] = true;
    }
  }
  if (!placed[0]) {
    joints.col(0).setZero();
    placed[0] = true;
  }
  for (const Bone& bone : skeleton.bones) {  // parents come before children
    if (!placed[bone.child]) {
      joints.col(bone.child) = joints.col(bone.parent) + Eigen::Vector3d(0, 0, 100);
      placed[bone.child] = true;
    }
  }
  // Limb swings that keep every bone length: legs and arms about the hips and shoulders,
  // knee and elbow bends.
  const double s = std::sin(phase), c = std::cos(phase);
  Swing(skeleton, {"rkne", "rank"}, "rhip", 0.35 * s, &joints);
  Swing(skeleton, {"rank"}, "rkne", -0.25 * (1.0 - c), &joints);
  Swing(skeleton, {"lkne", "lank"}, "lhip", -0.35 * s, &joints);
  Swing(skeleton, {"lank"}, "lkne", -0.25 * (1.0 + c), &joints);
  Swing(skeleton, {"relb", "rwri"}, "rsho", -0.3 * s, &joints);
  Swing(skeleton, {"rwri"}, "relb", 0.5 + 0.3 * s, &joints);
  Swing(skeleton, {"lelb", "lwri"}, "lsho", 0.3 * s, &joints);
  Swing(skeleton, {"lwri"}, "lelb", 0.5 - 0.3 * s, &joints);
  // Heading turns with the phase too.
  const Eigen::Matrix3d heading = Eigen::AngleAxisd(0.5 * phase, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return (heading * joints).colwise() + root_in_world;
}

Affine2d CropAffine(const Camera& camera, const Eigen::Vector3d& root_in_world, int size,
                    double box_mm) {
  const Eigen::Vector3d root_in_cam = camera.PointInCam(root_in_world);
  const double depth = std::max(root_in_cam.z(), 100.0);
  const std::optional<Eigen::Vector2d> projected = camera.Project(root_in_world);
  const Eigen::Vector2d center = projected ? *projected : Eigen::Vector2d(camera.cx, camera.cy);
  // The box's side in image pixels at the root's depth, mapped onto [-0.5, size - 0.5].
  const double side_px = camera.fx * box_mm / depth;
  const double scale = size / side_px;
  Affine2d affine;
  affine << scale, 0.0, 0.5 * (size - 1) - scale * center.x(),  //
      0.0, scale, 0.5 * (size - 1) - scale * center.y();
  return affine;
}

Frame RenderFrame(const Skeleton& skeleton, const std::vector<Camera>& cameras,
                  const Eigen::Matrix3Xd& joints, int heatmap_size, double sigma) {
  Frame frame;
  frame.info.sequence = "scene";
  frame.info.subject = "s1";
  frame.info.action = "standing";
  const int views = static_cast<int>(cameras.size());
  frame.heatmaps = HeatmapStack(views, skeleton.num_joints(), heatmap_size, heatmap_size);
  for (int v = 0; v < views; ++v) {
    frame.heatmaps.set_heatmap_from_image(v, CropAffine(cameras[v], joints.col(0), heatmap_size));
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      const std::optional<Eigen::Vector2d> pixel = cameras[v].Project(joints.col(j));
      if (pixel) AddBlob(*pixel, sigma, 1.0, v, j, &frame.heatmaps);
    }
  }
  frame.imu_directions = ImuDirectionsFromPose(skeleton, joints);
  frame.ground_truth = joints;
  return frame;
}

DatasetHeader SceneHeader(const Skeleton& skeleton, std::vector<CameraRig> rigs,
                          int heatmap_size) {
  DatasetHeader header;
  header.skeleton_name = skeleton.name;
  header.joint_names = skeleton.joint_names;
  for (int b = 0; b < skeleton.num_imu_limbs(); ++b) {
    header.imu_limb_names.push_back(ImuLimbName(skeleton, b));
  }
  header.rigs = std::move(rigs);
  header.heatmap_height = header.heatmap_width = heatmap_size;
  header.has_ground_truth = true;
  return header;
}

void AddBlob(const Eigen::Vector2d& pixel_in_image, double sigma, double amplitude, int view,
             int joint, HeatmapStack* heatmaps) {
  const Eigen::Vector2d center = heatmaps->ImageToHeatmap(view, pixel_in_image);
  const double radius = 5.0 * sigma;
  const int x_begin = std::max(0, static_cast<int>(std::floor(center.x() - radius)));
  const int x_end = std::min(heatmaps->width() - 1, static_cast<int>(std::ceil(center.x() + radius)));
  const int y_begin = std::max(0, static_cast<int>(std::floor(center.y() - radius)));
  const int y_end = std::min(heatmaps->height() - 1, static_cast<int>(std::ceil(center.y() + radius)));
  const double inv_two_sigma2 = 1.0 / (2.0 * sigma * sigma);
  for (int y = y_begin; y <= y_end; ++y) {
    for (int x = x_begin; x <= x_end; ++x) {
      const double d2 = (x - center.x()) * (x - center.x()) + (y - center.y()) * (y - center.y());
      const float value = static_cast<float>(amplitude * std::exp(-d2 * inv_two_sigma2));
      float& cell = heatmaps->at(view, joint, y, x);
      cell = std::max(cell, value);
    }
  }
}

void RingSceneTest::SetUp() {
  absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok()) << skeleton.status();
  skeleton_ = *skeleton;
  cameras_ = RingCameras(4);
}

}  // namespace orpose::testing
