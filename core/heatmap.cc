#include "core/heatmap.h"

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

HeatmapPeak FindPeak(const HeatmapStack& heatmaps, int view, int joint) {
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
  // SimpleBaseline's get_final_preds: a quarter pixel towards the larger neighbour.
  auto sign = [](double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); };
  if (px > 0 && px < width - 1) {
    peak.x() += 0.25 * sign(static_cast<double>(m[best + 1]) - m[best - 1]);
  }
  if (py > 0 && py < height - 1) {
    peak.y() += 0.25 * sign(static_cast<double>(m[best + width]) - m[best - width]);
  }
  HeatmapPeak result;
  result.pixel_in_heatmap = peak;
  result.pixel_in_image = heatmaps.HeatmapToImage(view, peak);
  result.value = m[best];
  return result;
}

}  // namespace orpose
