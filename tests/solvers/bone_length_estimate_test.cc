#include "solvers/bone_length_estimate.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/skeleton.h"
#include "gtest/gtest.h"
#include "io/skeleton_io.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

class BoneLengthEstimateTest : public testing::RingSceneTest {
 protected:
  // Peaks of `pose` with `noise_px` Gaussian noise per coordinate, confidence `value`.
  std::vector<std::vector<HeatmapPeak>> Peaks(const Eigen::Matrix3Xd& pose, double noise_px,
                                              double value, std::mt19937_64* random) const {
    std::normal_distribution<double> noise(0.0, noise_px);
    std::vector<std::vector<HeatmapPeak>> peaks(cameras_.size());
    for (size_t v = 0; v < cameras_.size(); ++v) {
      for (int j = 0; j < pose.cols(); ++j) {
        HeatmapPeak peak;
        peak.pixel_in_image =
            *cameras_[v].Project(pose.col(j)) + Eigen::Vector2d(noise(*random), noise(*random));
        peak.value = value;
        peaks[v].push_back(peak);
      }
    }
    return peaks;
  }
};

// 200 frames of one pose moving about, 2 px peak noise (≈ 8 mm per view at 5 m), 10 % of the
// frames with one joint's peak 150 px off in one view (a wrong detection): the medians are
// within 3 mm of every true length. A second subject with its lengths scaled by 1.1 gets its
// own estimates.
TEST_F(BoneLengthEstimateTest, RecoversKnownLengthsFromNoisyTriangulations) {
  std::mt19937_64 random(3);
  BoneLengthEstimator estimator(skeleton_, BoneLengthEstimateOptions{});
  std::vector<double> truth;
  for (int f = 0; f < 200; ++f) {
    const Eigen::Matrix3Xd pose = testing::StandingPose(
        skeleton_, Eigen::Vector3d(-500.0 + 5.0 * f, 200.0 * std::sin(0.05 * f), 950.0),
        0.1 * f);
    if (f == 0) truth = BoneLengths(skeleton_, pose);
    std::vector<std::vector<HeatmapPeak>> peaks = Peaks(pose, 2.0, 0.9, &random);
    if (f % 10 == 0) peaks[f % 4][f % skeleton_.num_joints()].pixel_in_image.x() += 150.0;
    estimator.AddFrame("a", cameras_, peaks);
    const Eigen::Vector3d root = pose.col(0);
    const Eigen::Matrix3Xd taller = ((pose.colwise() - root) * 1.1).colwise() + root;
    estimator.AddFrame("b", cameras_, Peaks(taller, 2.0, 0.9, &random));
  }
  // Bone lengths of StandingPose do not change with the phase.
  const std::vector<double> template_mm(skeleton_.num_bones(), 300.0);
  const auto estimates = estimator.Estimates(template_mm);
  ASSERT_EQ(estimates.size(), 2u);
  const BoneLengthEstimator::Estimate& a = estimates.at("a");
  const BoneLengthEstimator::Estimate& b = estimates.at("b");
  for (int bone = 0; bone < skeleton_.num_bones(); ++bone) {
    EXPECT_GE(a.samples[bone], 150) << bone;
    EXPECT_NEAR(a.lengths_mm[bone], truth[bone], 3.0) << bone;
    EXPECT_NEAR(b.lengths_mm[bone], 1.1 * truth[bone], 3.0) << bone;
  }
}

TEST_F(BoneLengthEstimateTest, UnconfidentFramesAreLeftOutAndTooFewKeepTheTemplate) {
  std::mt19937_64 random(4);
  BoneLengthEstimator estimator(skeleton_, BoneLengthEstimateOptions{});
  const Eigen::Matrix3Xd pose = testing::StandingPose(skeleton_, Eigen::Vector3d(0, 0, 950));
  for (int f = 0; f < 50; ++f) {
    estimator.AddFrame("low", cameras_, Peaks(pose, 0.5, 0.3, &random));    // below min_peak_value
    estimator.AddFrame("noisy", cameras_, Peaks(pose, 40.0, 0.9, &random));  // reprojection too large
  }
  for (int f = 0; f < 5; ++f) estimator.AddFrame("few", cameras_, Peaks(pose, 0.5, 0.9, &random));
  const std::vector<double> template_mm(skeleton_.num_bones(), 300.0);
  const auto estimates = estimator.Estimates(template_mm);
  EXPECT_EQ(estimates.at("low").samples[0], 0);
  EXPECT_EQ(estimates.at("low").lengths_mm, template_mm);
  EXPECT_LT(estimates.at("noisy").samples[3], 25);
  EXPECT_EQ(estimates.at("few").samples[0], 5);
  EXPECT_EQ(estimates.at("few").lengths_mm, template_mm);  // 5 < min_samples
}

}  // namespace
}  // namespace orpose
