// PCKh counts and the outside-crop share (core/metrics.h): one place counts both, for the
// runner (threads, shards) and the simulator alike.
#include <vector>

#include "core/metrics.h"
#include "gtest/gtest.h"
#include "io/skeleton_io.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

class PckhCountsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
    ASSERT_TRUE(skeleton.ok());
    skeleton_ = *skeleton;
    cameras_ = testing::RingCameras(2);
    truth_ = testing::StandingPose(skeleton_, Eigen::Vector3d(0, 0, 1000));
    frame_ = testing::RenderFrame(skeleton_, cameras_, truth_);
  }
  Skeleton skeleton_;
  std::vector<Camera> cameras_;
  Eigen::Matrix3Xd truth_;
  Frame frame_;
};

TEST_F(PckhCountsTest, ExactBlobsAreDetectedAndInsideTheCrop) {
  const PckhCounts counts = CountPckh(frame_.heatmaps, cameras_, truth_);
  for (int j = 0; j < skeleton_.num_joints(); ++j) {
    EXPECT_EQ(counts.counted[j], 2) << skeleton_.joint_names[j];
    EXPECT_EQ(counts.outside_crop[j], 0) << skeleton_.joint_names[j];
    for (int t = 0; t < 3; ++t) EXPECT_EQ(counts.detected[t][j], 2);
  }
  const GroupTable outside = OutsideCropTable(skeleton_, counts);
  for (double value : outside) EXPECT_EQ(value, 0.0);
}

TEST_F(PckhCountsTest, AJointInTheImageButOutsideTheCropIsCountedAndShown) {
  // Shrink view 0's crop to the upper body: the ankles (1 m below the root) fall outside it
  // but stay in the image; PCKh still counts them.
  const int lank = skeleton_.JointIndex("lank"), rank = skeleton_.JointIndex("rank");
  const int head = skeleton_.JointIndex("nose");
  frame_.heatmaps.set_heatmap_from_image(
      0, testing::CropAffine(cameras_[0], truth_.col(head), frame_.heatmaps.width(), 800.0));
  const PckhCounts counts = CountPckh(frame_.heatmaps, cameras_, truth_);
  EXPECT_EQ(counts.counted[lank], 2);
  EXPECT_EQ(counts.outside_crop[lank], 1);
  EXPECT_EQ(counts.outside_crop[rank], 1);
  EXPECT_EQ(counts.outside_crop[head], 0);
  const GroupTable outside = OutsideCropTable(skeleton_, counts);
  EXPECT_DOUBLE_EQ(outside[2], 50.0);  // Ankle: 2 of 4 (view, ankle) samples
  long outside_total = 0, counted_total = 0;
  for (int j = 0; j < skeleton_.num_joints(); ++j) {
    outside_total += counts.outside_crop[j];
    counted_total += counts.counted[j];
  }
  EXPECT_DOUBLE_EQ(outside[8], 100.0 * outside_total / counted_total);  // Mean (All)
}

TEST_F(PckhCountsTest, AJointOutsideTheImageIsNotCounted) {
  Eigen::Matrix3Xd truth = truth_;
  truth.col(skeleton_.JointIndex("lwri")) = Eigen::Vector3d(0, 0, 9000);  // above every image
  const PckhCounts counts = CountPckh(frame_.heatmaps, cameras_, truth);
  EXPECT_EQ(counts.counted[skeleton_.JointIndex("lwri")], 0);
  EXPECT_EQ(counts.outside_crop[skeleton_.JointIndex("lwri")], 0);
}

TEST_F(PckhCountsTest, TheAccumulatorSumsCountsInAnyOrder) {
  PckhAccumulator accumulator(skeleton_);
  PckhCounts summed, reversed;
  Frame cut = frame_;
  cut.heatmaps.set_heatmap_from_image(
      1, testing::CropAffine(cameras_[1], truth_.col(0), cut.heatmaps.width(), 900.0));
  const std::vector<const Frame*> frames = {&frame_, &cut, &cut};
  for (const Frame* frame : frames) {
    accumulator.Add(frame->heatmaps, cameras_, truth_);
    summed.Add(CountPckh(frame->heatmaps, cameras_, truth_));
  }
  for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
    reversed.Add(CountPckh((*it)->heatmaps, cameras_, truth_));
  }
  EXPECT_EQ(accumulator.counts().outside_crop, summed.outside_crop);
  EXPECT_EQ(reversed.outside_crop, summed.outside_crop);
  EXPECT_EQ(reversed.detected, summed.detected);
  EXPECT_GT(OutsideCropTable(skeleton_, summed)[8], 0.0);
  for (int t = 0; t < 3; ++t) {
    const GroupTable a = accumulator.Table(t), b = PckhTables(skeleton_, summed)[t];
    for (std::size_t c = 0; c < a.size(); ++c) EXPECT_EQ(a[c], b[c]);
  }
  EXPECT_EQ(accumulator.OutsideCrop(), OutsideCropTable(skeleton_, summed));
  // Empty counts (a worker without frames with ground truth) add nothing, either side.
  PckhCounts empty, copy = summed;
  copy.Add(empty);
  empty.Add(summed);
  EXPECT_EQ(copy.outside_crop, summed.outside_crop);
  EXPECT_EQ(empty.detected, summed.detected);
}

TEST(OutsideHeatmapTest, PixelEdgesBound) {
  EXPECT_FALSE(OutsideHeatmap(Eigen::Vector2d(-0.5, 63.5), 64, 64));
  EXPECT_TRUE(OutsideHeatmap(Eigen::Vector2d(-0.51, 10), 64, 64));
  EXPECT_TRUE(OutsideHeatmap(Eigen::Vector2d(10, 63.51), 64, 64));
  EXPECT_FALSE(OutsideHeatmap(Eigen::Vector2d(31.5, 20.0), 64, 32));
  EXPECT_TRUE(OutsideHeatmap(Eigen::Vector2d(20.0, 31.6), 64, 32));
}

}  // namespace
}  // namespace orpose
