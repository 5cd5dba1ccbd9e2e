#ifndef ORPOSE_TESTS_TESTING_SCENE_H_
#define ORPOSE_TESTS_TESTING_SCENE_H_

#include <vector>

#include "Eigen/Core"
#include "core/camera.h"
#include "core/frame.h"
#include "core/skeleton.h"
#include "gtest/gtest.h"
#include "io/dataset.h"

namespace orpose::testing {

// A ring of `num_views` cameras (1920×1080, f = 1285 px, no distortion) at `radius_mm` from
// the origin and 2300 mm high, each looking at (0, 0, 1000).
std::vector<Camera> RingCameras(int num_views, double radius_mm = 5400.0);

// A standing totalcapture16-like pose with the root at `root_in_world` (mm, Z up), arms
// slightly spread; `phase` (radians) swings the limbs so that different calls differ.
Eigen::Matrix3Xd StandingPose(const Skeleton& skeleton, const Eigen::Vector3d& root_in_world,
                              double phase = 0.0);

// The crop of the simulator in simplified form: a square box of `box_mm` around the root,
// projected, mapped to a heatmap of `size` × `size`.
Affine2d CropAffine(const Camera& camera, const Eigen::Vector3d& root_in_world, int size,
                    double box_mm = 2000.0);

// A frame whose heatmaps are Gaussian blobs (σ = `sigma` heatmap px, peak 1) at the exact
// projections of `joints`, the IMU directions exact, and the ground truth set.
Frame RenderFrame(const Skeleton& skeleton, const std::vector<Camera>& cameras,
                  const Eigen::Matrix3Xd& joints, int heatmap_size = 64, double sigma = 2.0);

// The header of a dataset of RenderFrame frames of `skeleton`: its joint and IMU limb names,
// `rigs`, `heatmap_size` × `heatmap_size` heatmaps, with ground truth.
DatasetHeader SceneHeader(const Skeleton& skeleton, std::vector<CameraRig> rigs,
                          int heatmap_size = 64);

// The mean over joints of the distance between two 3 × J poses (one frame's MPJPE, mm).
inline double MeanJointError(const Eigen::Matrix3Xd& predicted, const Eigen::Matrix3Xd& truth) {
  return (predicted - truth).colwise().norm().mean();
}

// Adds a Gaussian blob (σ = `sigma` heatmap px, peak `amplitude`) at `pixel_in_image` to one
// map (max with the existing values).
void AddBlob(const Eigen::Vector2d& pixel_in_image, double sigma, double amplitude, int view,
             int joint, HeatmapStack* heatmaps);

// The scene of the solver and fusion tests: the totalcapture16 skeleton and RingCameras(4).
// A fixture that adds its own SetUp calls RingSceneTest::SetUp() first.
class RingSceneTest : public ::testing::Test {
 protected:
  void SetUp() override;

  Skeleton skeleton_;
  std::vector<Camera> cameras_;
};

}  // namespace orpose::testing

#endif  // ORPOSE_TESTS_TESTING_SCENE_H_
