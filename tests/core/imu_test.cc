#include "core/imu.h"

#include <cmath>

#include "gtest/gtest.h"
#include "io/skeleton_io.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

Eigen::Quaterniond About(const Eigen::Vector3d& axis, double degrees) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()));
}

TEST(ImuDirectionsTest, DirectionsOfAHandPlacedPose) {
  const absl::StatusOr<Skeleton> s = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(s.ok()) << s.status();
  Eigen::Matrix3Xd joints = Eigen::Matrix3Xd::Zero(3, s->num_joints());
  joints.col(s->JointIndex("rhip")) << 0, -100, 1000;
  joints.col(s->JointIndex("rkne")) << 0, -100, 600;    // straight down: (0, 0, −1)
  joints.col(s->JointIndex("rank")) << 300, -100, 200;  // (300, 0, −400) / 500
  joints.col(s->JointIndex("lsho")) << 0, 200, 1500;
  joints.col(s->JointIndex("lelb")) = joints.col(s->JointIndex("lsho"));  // zero length
  const ImuDirections d = ImuDirectionsFromPose(*s, joints);
  ASSERT_EQ(d.cols(), 8);
  EXPECT_TRUE(d.col(0).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(d.col(1).isApprox(Eigen::Vector3d(0.6, 0, -0.8)));
  EXPECT_TRUE(IsMissing(d.col(4)));
  EXPECT_FALSE(IsMissing(d.col(0)));
}

TEST(ImuDirectionsTest, UnitDirectionsOfTheStandingPose) {
  const absl::StatusOr<Skeleton> s = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(s.ok());
  const Eigen::Matrix3Xd joints = testing::StandingPose(*s, Eigen::Vector3d(100, 200, 1000), 0.7);
  const ImuDirections d = ImuDirectionsFromPose(*s, joints);
  for (int b = 0; b < s->num_imu_limbs(); ++b) {
    EXPECT_NEAR(d.col(b).norm(), 1.0, 1e-12);
    const Eigen::Vector3d limb = joints.col(s->imu_limbs[b].child) - joints.col(s->imu_limbs[b].parent);
    EXPECT_NEAR(d.col(b).dot(limb), limb.norm(), 1e-9);  // parallel, same sense
  }
}

TEST(ImuDirectionsTest, IsMissingOnAnyNaN) {
  EXPECT_TRUE(IsMissing(Eigen::Vector3d(0, std::nan(""), 1)));
  EXPECT_FALSE(IsMissing(Eigen::Vector3d(0, 0, 1)));
}

TEST(LimbDirectionFromSensorTest, HandComputedComposition) {
  ImuCalibration calibration;
  calibration.world_from_inertial = About(Eigen::Vector3d::UnitZ(), 90);
  calibration.bone_from_sensor = About(Eigen::Vector3d::UnitY(), 90);
  calibration.limb_axis_in_bone = Eigen::Vector3d::UnitX();
  // Ry(−90)·x = z, Rx(90)·z = −y, Rz(90)·(−y) = x.
  const Eigen::Vector3d d = LimbDirectionFromSensor(About(Eigen::Vector3d::UnitX(), 90), calibration);
  EXPECT_TRUE(d.isApprox(Eigen::Vector3d::UnitX(), 1e-12)) << d.transpose();
}

TEST(LimbDirectionFromSensorTest, RecoversTheBoneFromASimulatedReading) {
  ImuCalibration calibration;
  calibration.world_from_inertial = About(Eigen::Vector3d(1, 2, 3), 40);
  calibration.bone_from_sensor = About(Eigen::Vector3d(-1, 0, 2), 75);
  calibration.limb_axis_in_bone = Eigen::Vector3d(0, -1, 0);
  const Eigen::Quaterniond world_from_bone = About(Eigen::Vector3d(0.3, -1, 0.2), 130);
  // inertial_from_sensor = world_from_inertial⁻¹ · world_from_bone · bone_from_sensor.
  const Eigen::Quaterniond reading =
      calibration.world_from_inertial.conjugate() * world_from_bone * calibration.bone_from_sensor;
  const Eigen::Vector3d expected = world_from_bone * calibration.limb_axis_in_bone;
  EXPECT_TRUE(LimbDirectionFromSensor(reading, calibration).isApprox(expected, 1e-12));
  // q and −q are the same rotation; a non-unit quaternion is normalised.
  const Eigen::Quaterniond negated(-reading.w(), -reading.x(), -reading.y(), -reading.z());
  EXPECT_TRUE(LimbDirectionFromSensor(negated, calibration).isApprox(expected, 1e-12));
  const Eigen::Quaterniond scaled(2 * reading.w(), 2 * reading.x(), 2 * reading.y(), 2 * reading.z());
  EXPECT_TRUE(LimbDirectionFromSensor(scaled, calibration).isApprox(expected, 1e-12));
}

TEST(LimbDirectionFromSensorTest, MissingReadingGivesNaN) {
  const ImuCalibration calibration;
  EXPECT_TRUE(IsMissing(LimbDirectionFromSensor(Eigen::Quaterniond(std::nan(""), 0, 0, 0), calibration)));
  EXPECT_TRUE(IsMissing(LimbDirectionFromSensor(Eigen::Quaterniond(0, 0, 0, 0), calibration)));
}

}  // namespace
}  // namespace orpose
