#include "io/skeleton_io.h"
#include "sim/imu_model.h"

#include <cmath>
#include <random>

#include "core/imu.h"
#include "core/skeleton.h"
#include "gtest/gtest.h"
#include "sim/motion.h"

namespace orpose::sim {
namespace {

// The built-in motion mapped to totalcapture16 (the map of configs/sim/builtin.yaml).
std::vector<Eigen::Matrix3Xd> BuiltinPoses(const Skeleton& skeleton) {
  const MotionClip clip = BuiltinMotion(BuiltinMotionOptions());
  const std::vector<std::pair<std::string, std::vector<std::string>>> names = {
      {"root", {"Hips"}},         {"rhip", {"RightUpLeg"}},   {"rkne", {"RightLeg"}},
      {"rank", {"RightFoot"}},    {"lhip", {"LeftUpLeg"}},    {"lkne", {"LeftLeg"}},
      {"lank", {"LeftFoot"}},     {"belly", {"Spine"}},       {"neck", {"Spine1"}},
      {"nose", {"Head", "HeadTop_End"}}, {"lsho", {"LeftArm"}}, {"lelb", {"LeftForeArm"}},
      {"lwri", {"LeftHand"}},     {"rsho", {"RightArm"}},     {"relb", {"RightForeArm"}},
      {"rwri", {"RightHand"}}};
  std::vector<std::vector<std::string>> spec(skeleton.num_joints());
  for (const auto& [target, sources] : names) spec[skeleton.JointIndex(target)] = sources;
  const absl::StatusOr<JointMap> map = ResolveJointMap(clip, spec);
  EXPECT_TRUE(map.ok()) << map.status();
  std::vector<Eigen::Matrix3Xd> poses;
  for (const Eigen::Matrix3Xd& frame : clip.frames) poses.push_back(MapPose(*map, frame));
  return poses;
}

TEST(ImuNoiseModelTest, MeanErrorsPerSensorAreXsensLike) {
  const absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok()) << skeleton.status();
  const std::vector<Eigen::Matrix3Xd> poses = BuiltinPoses(*skeleton);
  for (uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    const ImuNoiseModel model(*skeleton, ImuNoiseOptions(), &rng);
    // Several sequences, each with its own drift.
    std::vector<double> sum(skeleton->num_imu_limbs(), 0.0);
    int count = 0;
    for (int sequence = 0; sequence < 4; ++sequence) {
      const std::vector<ImuDirections> measured = model.SimulateSequence(poses, 1.0 / 30, &rng);
      ASSERT_EQ(measured.size(), poses.size());
      for (size_t f = 0; f < poses.size(); ++f) {
        const ImuDirections truth = ImuDirectionsFromPose(*skeleton, poses[f]);
        for (int b = 0; b < skeleton->num_imu_limbs(); ++b) {
          EXPECT_NEAR(measured[f].col(b).norm(), 1.0, 1e-12);
          sum[b] += AngleDeg(measured[f].col(b), truth.col(b));
        }
        ++count;
      }
    }
    for (int b = 0; b < skeleton->num_imu_limbs(); ++b) {
      const double mean = sum[b] / count;
      EXPECT_GE(mean, 2.0) << "seed " << seed << " sensor " << b;
      EXPECT_LE(mean, 8.0) << "seed " << seed << " sensor " << b;
    }
  }
}

TEST(ImuNoiseModelTest, IdealModeIsExact) {
  const absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok());
  const std::vector<Eigen::Matrix3Xd> poses = BuiltinPoses(*skeleton);
  ImuNoiseOptions options;
  options.mode = ImuNoiseOptions::Mode::kIdeal;
  std::mt19937_64 rng(9);
  const ImuNoiseModel model(*skeleton, options, &rng);
  const std::vector<ImuDirections> measured = model.SimulateSequence(poses, 1.0 / 30, &rng);
  for (size_t f = 0; f < poses.size(); f += 17) {
    EXPECT_TRUE(measured[f].isApprox(ImuDirectionsFromPose(*skeleton, poses[f]), 1e-15));
  }
}

TEST(ImuNoiseModelTest, HeadingDriftIsSlow) {
  // Drift only: consecutive frames differ far less than frames a long time apart.
  const absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok());
  std::vector<Eigen::Matrix3Xd> poses(3000, BuiltinPoses(*skeleton)[0]);
  ImuNoiseOptions options;
  options.misalignment_min_deg = options.misalignment_max_deg = 0.0;
  options.white_noise_deg = 0.0;
  options.heading_drift_deg_per_sqrt_s = 2.0;
  options.heading_reversion_s = 0.0;  // a pure random walk from 0
  std::mt19937_64 rng(4);
  const ImuNoiseModel model(*skeleton, options, &rng);
  const std::vector<ImuDirections> measured = model.SimulateSequence(poses, 0.1, &rng);
  // A limb with a horizontal component shows the heading: the left upper arm of the pose.
  double step = 0.0, span = 0.0;
  for (int b = 0; b < skeleton->num_imu_limbs(); ++b) {
    for (size_t f = 1; f < measured.size(); ++f) {
      step = std::max(step, AngleDeg(measured[f].col(b), measured[f - 1].col(b)));
    }
    span = std::max(span, AngleDeg(measured.back().col(b), measured.front().col(b)));
  }
  EXPECT_LT(step, 3.0);
  EXPECT_GT(span, 3.0 * step);
}

}  // namespace
}  // namespace orpose::sim

namespace orpose::sim {
namespace {

TEST(ImuNoiseFitTest, FittedModelMatchesTheRecordingItWasFittedOn) {
  // A "recording" from the model itself with per-sensor values, heavy-tailed on two sensors;
  // the fit must give back its per-sensor mean and p95 errors within 1°.
  const absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok());
  const std::vector<Eigen::Matrix3Xd> poses = BuiltinPoses(*skeleton);
  ImuNoiseOptions truth;
  truth.sensors["rkne-rank"].misalignment_deg = 7.0;
  truth.sensors["rkne-rank"].white_noise_dof = 3.0;
  truth.sensors["lelb-lwri"].white_noise_deg = 2.5;
  truth.sensors["lelb-lwri"].white_noise_dof = 2.0;
  truth.sensors["lsho-lelb"].heading_drift_deg_per_sqrt_s = 2.0;
  std::mt19937_64 rng(21);
  const ImuNoiseModel model(*skeleton, truth, &rng);
  const std::vector<ImuDirections> recorded = model.SimulateSequence(poses, 1.0 / 30, &rng);
  const std::vector<ImuSequenceData> sequences = {{&poses, 1.0 / 30, &recorded}};
  const ImuNoiseOptions fitted = FitImuNoiseModel(*skeleton, sequences, 6, 4, 5, nullptr);
  ASSERT_EQ(fitted.sensors.size(), 8u);
  EXPECT_NEAR(*fitted.sensors.at("rkne-rank").misalignment_deg, 7.0, 2.0);
  const ImuErrorStats want = RecordedImuErrors(*skeleton, sequences);
  const ImuErrorStats got = SimulatedImuErrors(*skeleton, fitted, sequences, 4, 5);
  for (int b = 0; b < skeleton->num_imu_limbs(); ++b) {
    EXPECT_NEAR(got.mean_deg[b], want.mean_deg[b], 1.0) << "sensor " << b;
    EXPECT_NEAR(got.p95_deg[b], want.p95_deg[b], 1.0) << "sensor " << b;
  }
}

TEST(ImuNoiseFitTest, PerSensorValuesReplaceTheGlobalOnesForThatSensorOnly) {
  const absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok());
  const std::vector<Eigen::Matrix3Xd> poses = BuiltinPoses(*skeleton);
  ImuNoiseOptions options;
  std::mt19937_64 rng_a(3), rng_b(3);
  const std::vector<ImuDirections> plain =
      ImuNoiseModel(*skeleton, options, &rng_a).SimulateSequence(poses, 1.0 / 30, &rng_a);
  SensorNoiseOptions& fixed = options.sensors["lhip-lkne"];  // IMU limb 2
  fixed.misalignment_deg = 10.0;
  fixed.heading_drift_deg_per_sqrt_s = 0.0;
  fixed.white_noise_deg = 0.0;
  const std::vector<ImuDirections> changed =
      ImuNoiseModel(*skeleton, options, &rng_b).SimulateSequence(poses, 1.0 / 30, &rng_b);
  for (size_t f = 0; f < poses.size(); f += 23) {
    const ImuDirections truth = ImuDirectionsFromPose(*skeleton, poses[f]);
    // No drift, no white noise: exactly the fixed tilt (the stationary start is σ_d·… = 0).
    EXPECT_NEAR(AngleDeg(changed[f].col(2), truth.col(2)), 10.0, 1e-9);
    for (int b : {0, 1, 3, 4, 5, 6, 7}) {
      EXPECT_TRUE(changed[f].col(b).isApprox(plain[f].col(b), 1e-15)) << b;
    }
  }
}

}  // namespace
}  // namespace orpose::sim
