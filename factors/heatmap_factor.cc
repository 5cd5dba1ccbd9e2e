#include "factors/heatmap_factor.h"

#include <algorithm>
#include <cmath>

namespace orpose {

HeatmapInterpolator::HeatmapInterpolator(const float* map, int height, int width,
                                         const Affine2d& heatmap_from_image)
    : height_(height),
      width_(width),
      heatmap_from_image_(heatmap_from_image),
      padded_(static_cast<size_t>(height + 2 * kPadding) * (width + 2 * kPadding), 0.0f),
      grid_(padded_.data(), -kPadding, height + kPadding, -kPadding, width + kPadding),
      interpolator_(grid_) {
  const int padded_width = width + 2 * kPadding;
  for (int y = 0; y < height; ++y) {
    const float* row = map + static_cast<size_t>(y) * width;
    float* padded_row = padded_.data() + static_cast<size_t>(y + kPadding) * padded_width + kPadding;
    for (int x = 0; x < width; ++x) {
      // A non-finite value (corrupt input) reads as 0 rather than poisoning the interpolation.
      padded_row[x] = std::isfinite(row[x]) ? row[x] : 0.0f;
      max_value_ = std::max(max_value_, static_cast<double>(padded_row[x]));
    }
  }
}

HeatmapInterpolator::HeatmapInterpolator(const HeatmapStack& heatmaps, int view, int joint)
    : HeatmapInterpolator(heatmaps.map(view, joint), heatmaps.height(), heatmaps.width(),
                          heatmaps.heatmap_from_image(view)) {}

}  // namespace orpose
