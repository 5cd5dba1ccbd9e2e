#include "factors/heatmap_factor.h"

#include <algorithm>
#include <cmath>

namespace orpose {

HeatmapInterpolator::HeatmapInterpolator(const float* map, int height, int width,
                                         const Affine2d& heatmap_from_image) {
  Assign(map, height, width, heatmap_from_image);
}

HeatmapInterpolator::HeatmapInterpolator(const HeatmapStack& heatmaps, int view, int joint) {
  Assign(heatmaps, view, joint);
}

void HeatmapInterpolator::Assign(const HeatmapStack& heatmaps, int view, int joint) {
  Assign(heatmaps.map(view, joint), heatmaps.height(), heatmaps.width(),
         heatmaps.heatmap_from_image(view));
}

void HeatmapInterpolator::Assign(const float* map, int height, int width,
                                 const Affine2d& heatmap_from_image) {
  height_ = height;
  width_ = width;
  heatmap_from_image_ = heatmap_from_image;
  const size_t padded_size = static_cast<size_t>(height + 2 * kPadding) * (width + 2 * kPadding);
  // Only the border needs zeros once the interior is overwritten; resetting all is simpler and
  // cheap once the buffer's pages are resident.
  padded_.assign(padded_size, 0.0f);
  interpolator_.reset();
  grid_.emplace(padded_.data(), -kPadding, height + kPadding, -kPadding, width + kPadding);
  interpolator_.emplace(*grid_);
  max_value_ = 0.0;
  const int padded_width = width + 2 * kPadding;
  int best_x = 0, best_y = 0;
  for (int y = 0; y < height; ++y) {
    const float* row = map + static_cast<size_t>(y) * width;
    float* padded_row = padded_.data() + static_cast<size_t>(y + kPadding) * padded_width + kPadding;
    for (int x = 0; x < width; ++x) {
      // A non-finite value (corrupt input) reads as 0 rather than poisoning the interpolation.
      padded_row[x] = std::isfinite(row[x]) ? row[x] : 0.0f;
      if (padded_row[x] > max_value_) {
        max_value_ = padded_row[x];
        best_x = x;
        best_y = y;
      }
    }
  }
  // The interpolant's maximum near the largest sample: 5 × 5 probes 0.5 px apart over ±1 px,
  // then 5 × 5 probes 0.125 px apart around the best (a peak located to 1/16 px).
  peak_value_ = max_value_;
  if (max_value_ <= 0.0) return;
  double center_x = best_x, center_y = best_y;
  for (const double step : {0.5, 0.125}) {
    double next_x = center_x, next_y = center_y;
    for (int i = -2; i <= 2; ++i) {
      for (int k = -2; k <= 2; ++k) {
        const double x = center_x + k * step, y = center_y + i * step;
        const double value = Sample(x, y);
        if (value > peak_value_) {
          peak_value_ = value;
          next_x = x;
          next_y = y;
        }
      }
    }
    center_x = next_x;
    center_y = next_y;
  }
}

}  // namespace orpose
