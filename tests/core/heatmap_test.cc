#include "core/heatmap.h"

#include <cmath>

#include "gtest/gtest.h"

namespace orpose {
namespace {

// A 1 × 1 × 3 × 4 stack with value 10·y + x at (x, y).
HeatmapStack Ramp() {
  HeatmapStack heatmaps(1, 1, 3, 4);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) heatmaps.at(0, 0, y, x) = 10.0f * y + x;
  }
  return heatmaps;
}

TEST(HeatmapStackTest, LayoutIsViewJointRowColumn) {
  HeatmapStack heatmaps(2, 3, 4, 5);
  EXPECT_EQ(heatmaps.values().size(), 2u * 3 * 4 * 5);
  heatmaps.at(1, 2, 3, 4) = 7.0f;
  EXPECT_EQ(heatmaps.values().back(), 7.0f);
  heatmaps.at(1, 0, 1, 2) = 5.0f;
  EXPECT_EQ(heatmaps.values()[((1 * 3 + 0) * 4 + 1) * 5 + 2], 5.0f);
  EXPECT_EQ(heatmaps.map(1, 0)[1 * 5 + 2], 5.0f);
  EXPECT_TRUE(heatmaps.heatmap_from_image(1).isApprox(Affine2d::Identity()));
}

TEST(HeatmapStackTest, BilinearSamplingInside) {
  const HeatmapStack heatmaps = Ramp();
  EXPECT_DOUBLE_EQ(heatmaps.Sample(0, 0, 2.0, 1.0), 12.0);
  // The ramp is linear, so bilinear interpolation reproduces it: 10·1.25 + 1.5.
  EXPECT_NEAR(heatmaps.Sample(0, 0, 1.5, 1.25), 14.0, 1e-9);
  // A non-linear case: corners 0, 1, 10, 11 weighted (0.7·0.6, 0.3·0.6, 0.7·0.4, 0.3·0.4).
  HeatmapStack product(1, 1, 2, 2);
  product.at(0, 0, 0, 0) = 1.0f;
  product.at(0, 0, 0, 1) = 2.0f;
  product.at(0, 0, 1, 0) = 4.0f;
  product.at(0, 0, 1, 1) = 8.0f;
  EXPECT_NEAR(product.Sample(0, 0, 0.3, 0.4), 0.7 * 0.6 * 1 + 0.3 * 0.6 * 2 + 0.7 * 0.4 * 4 + 0.3 * 0.4 * 8,
              1e-6);
  EXPECT_NEAR(product.Sample(0, 0, 1.0, 1.0), 8.0, 1e-9);
}

TEST(HeatmapStackTest, SamplingIsZeroPaddedOutside) {
  const HeatmapStack heatmaps = Ramp();
  // Half-way into the padding band: half the edge value.
  EXPECT_NEAR(heatmaps.Sample(0, 0, -0.5, 1.0), 0.5 * 10.0, 1e-9);
  EXPECT_NEAR(heatmaps.Sample(0, 0, 3.5, 2.0), 0.5 * 23.0, 1e-9);
  EXPECT_NEAR(heatmaps.Sample(0, 0, 2.0, 2.25), 0.75 * 22.0, 1e-9);
  EXPECT_EQ(heatmaps.Sample(0, 0, -1.0, 1.0), 0.0);
  EXPECT_EQ(heatmaps.Sample(0, 0, 4.0, 1.0), 0.0);
  EXPECT_EQ(heatmaps.Sample(0, 0, 1.0, 3.0), 0.0);
  EXPECT_EQ(heatmaps.Sample(0, 0, 1.0, -7.0), 0.0);
  EXPECT_EQ(heatmaps.Sample(0, 0, 1e12, 1.0), 0.0);
  EXPECT_EQ(heatmaps.Sample(0, 0, std::nan(""), 1.0), 0.0);
}

TEST(HeatmapStackTest, AffineMapsImageToHeatmapAndBack) {
  HeatmapStack heatmaps(2, 1, 8, 8);
  Affine2d affine;
  affine << 0.1, 0.0, -20.0, 0.0, 0.1, -5.0;
  heatmaps.set_heatmap_from_image(1, affine);
  const Eigen::Vector2d in_heatmap = heatmaps.ImageToHeatmap(1, Eigen::Vector2d(230.0, 80.0));
  EXPECT_NEAR(in_heatmap.x(), 3.0, 1e-12);
  EXPECT_NEAR(in_heatmap.y(), 3.0, 1e-12);
  const Eigen::Vector2d back = heatmaps.HeatmapToImage(1, in_heatmap);
  EXPECT_NEAR(back.x(), 230.0, 1e-9);
  EXPECT_NEAR(back.y(), 80.0, 1e-9);
  heatmaps.at(1, 0, 3, 3) = 2.0f;
  EXPECT_NEAR(heatmaps.SampleImage(1, 0, Eigen::Vector2d(230.0, 80.0)), 2.0, 1e-9);
  EXPECT_NEAR(heatmaps.SampleImage(1, 0, Eigen::Vector2d(235.0, 80.0)), 1.0, 1e-9);
  EXPECT_EQ(heatmaps.SampleImage(0, 0, Eigen::Vector2d(3.0, 3.0)), 0.0);  // view 0 is empty
}

TEST(FindPeakTest, QuarterPixelTowardsTheLargerNeighbour) {
  HeatmapStack heatmaps(1, 2, 6, 7);
  Affine2d affine;
  affine << 0.5, 0.0, 1.0, 0.0, 0.25, 2.0;  // image = ((hx − 1) / 0.5, (hy − 2) / 0.25)
  heatmaps.set_heatmap_from_image(0, affine);
  heatmaps.at(0, 1, 3, 4) = 1.0f;
  heatmaps.at(0, 1, 3, 5) = 0.6f;  // right > left: +0.25 in x
  heatmaps.at(0, 1, 3, 3) = 0.2f;
  heatmaps.at(0, 1, 2, 4) = 0.5f;  // up > down: −0.25 in y
  heatmaps.at(0, 1, 4, 4) = 0.1f;
  const HeatmapPeak peak = FindPeak(heatmaps, 0, 1);
  EXPECT_DOUBLE_EQ(peak.value, 1.0);
  EXPECT_DOUBLE_EQ(peak.pixel_in_heatmap.x(), 4.25);
  EXPECT_DOUBLE_EQ(peak.pixel_in_heatmap.y(), 2.75);
  EXPECT_NEAR(peak.pixel_in_image.x(), (4.25 - 1.0) / 0.5, 1e-12);
  EXPECT_NEAR(peak.pixel_in_image.y(), (2.75 - 2.0) / 0.25, 1e-12);
}

TEST(FindPeakTest, NoShiftOnEqualNeighboursOrAtTheBorder) {
  HeatmapStack heatmaps(1, 1, 5, 5);
  heatmaps.at(0, 0, 2, 0) = 1.0f;  // left border: no x shift
  heatmaps.at(0, 0, 2, 1) = 0.5f;
  heatmaps.at(0, 0, 1, 0) = 0.3f;  // equal vertical neighbours: no y shift
  heatmaps.at(0, 0, 3, 0) = 0.3f;
  const HeatmapPeak peak = FindPeak(heatmaps, 0, 0);
  EXPECT_DOUBLE_EQ(peak.pixel_in_heatmap.x(), 0.0);
  EXPECT_DOUBLE_EQ(peak.pixel_in_heatmap.y(), 2.0);
}

TEST(FindPeakTest, TiesGoToTheFirstInRowMajorOrder) {
  HeatmapStack heatmaps(1, 1, 5, 5);
  heatmaps.at(0, 0, 3, 1) = 1.0f;
  heatmaps.at(0, 0, 1, 3) = 1.0f;
  const HeatmapPeak peak = FindPeak(heatmaps, 0, 0);
  EXPECT_DOUBLE_EQ(peak.pixel_in_heatmap.x(), 3.0);
  EXPECT_DOUBLE_EQ(peak.pixel_in_heatmap.y(), 1.0);
}

TEST(FindPeakTest, RecoversASubPixelGaussianToAQuarterPixel) {
  HeatmapStack heatmaps(1, 1, 32, 32);
  const double cx = 12.3, cy = 17.8;
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      heatmaps.at(0, 0, y, x) =
          static_cast<float>(std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / 8.0));
    }
  }
  const HeatmapPeak peak = FindPeak(heatmaps, 0, 0);
  EXPECT_DOUBLE_EQ(peak.pixel_in_heatmap.x(), 12.25);
  EXPECT_DOUBLE_EQ(peak.pixel_in_heatmap.y(), 17.75);
}

TEST(FindPeakTest, GaussianRefinementIsExactForAGaussianBlob) {
  HeatmapStack heatmaps(1, 1, 32, 32);
  const double cx = 12.3, cy = 17.8;
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      heatmaps.at(0, 0, y, x) =
          static_cast<float>(std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / 8.0));
    }
  }
  const HeatmapPeak peak = FindPeak(heatmaps, 0, 0, PeakRefinement::kGaussian);
  EXPECT_NEAR(peak.pixel_in_heatmap.x(), cx, 1e-4);
  EXPECT_NEAR(peak.pixel_in_heatmap.y(), cy, 1e-4);
}

TEST(FindPeakTest, GaussianRefinementFallsBackWhereANeighbourIsZero) {
  HeatmapStack heatmaps(1, 1, 5, 5);
  heatmaps.at(0, 0, 2, 2) = 1.0f;
  heatmaps.at(0, 0, 2, 3) = 0.5f;  // left neighbour 0: quarter pixel to the right
  heatmaps.at(0, 0, 1, 2) = 0.5f;  // both vertical neighbours > 0: log-parabola vertex
  heatmaps.at(0, 0, 3, 2) = 0.25f;
  const HeatmapPeak peak = FindPeak(heatmaps, 0, 0, PeakRefinement::kGaussian);
  EXPECT_DOUBLE_EQ(peak.pixel_in_heatmap.x(), 2.25);
  // ln: (−ln 2, 0, −2 ln 2), curvature −3 ln 2, shift (−ln 2 + 2 ln 2) / (2 · −3 ln 2) = −1/6.
  EXPECT_NEAR(peak.pixel_in_heatmap.y(), 2.0 - 1.0 / 6.0, 1e-12);
}

}  // namespace
}  // namespace orpose
