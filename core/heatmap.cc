#include "core/heatmap.h"

#include <algorithm>
#include <cmath>

#include "Eigen/Dense"

namespace orpose {

HeatmapStack::HeatmapStack(int views, int joints, int height, int width)
    : views_(views),
      joints_(joints),
      height_(height),
      width_(width),
      values_(static_cast<size_t>(views) * joints * height * width, 0.0f),
      heatmap_from_image_(views, Affine2d::Identity()) {}

Eigen::Vector2d HeatmapStack::HeatmapToImage(int view, const Eigen::Vector2d& pixel_in_heatmap) const {
  const Affine2d& a = heatmap_from_image_[view];
  return a.leftCols<2>().inverse() * (pixel_in_heatmap - a.col(2));
}

namespace {

// Shift of the peak at `center` given its neighbours `before` and `after` along one axis.
double Refine(double before, double center, double after, PeakRefinement refinement) {
  if (refinement == PeakRefinement::kGaussian && before > 0.0 && after > 0.0 && center > 0.0) {
    // Parabola through (−1, ln b), (0, ln c), (1, ln a): vertex at (ln b − ln a) / (2 curvature).
    const double lb = std::log(before), lc = std::log(center), la = std::log(after);
    const double curvature = lb - 2.0 * lc + la;
    if (curvature < 0.0) return std::clamp(0.5 * (lb - la) / curvature, -0.5, 0.5);
  }
  const double diff = after - before;
  return diff > 0.0 ? 0.25 : (diff < 0.0 ? -0.25 : 0.0);
}

}  // namespace

HeatmapPeak FindPeak(const HeatmapStack& heatmaps, int view, int joint,
                     PeakRefinement refinement) {
  const int width = heatmaps.width(), height = heatmaps.height();
  const float* m = heatmaps.map(view, joint);
  const int size = width * height;
  if (size == 0) return HeatmapPeak{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), 0.0};
  int best = 0;
  for (int i = 1; i < size; ++i) {
    if (m[i] > m[best]) best = i;
  }
  const int px = best % width, py = best / width;
  Eigen::Vector2d peak(px, py);
  if (px > 0 && px < width - 1) {
    peak.x() += Refine(m[best - 1], m[best], m[best + 1], refinement);
  }
  if (py > 0 && py < height - 1) {
    peak.y() += Refine(m[best - width], m[best], m[best + width], refinement);
  }
  HeatmapPeak result;
  result.pixel_in_heatmap = peak;
  result.pixel_in_image = heatmaps.HeatmapToImage(view, peak);
  result.value = m[best];
  return result;
}

}  // namespace orpose
