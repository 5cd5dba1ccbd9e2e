#include "factors/heatmap_factor.h"

#include <algorithm>
#include <cmath>

namespace orpose {

namespace {

constexpr double kExtrapolationMinFraction = 0.02;  // of the map's maximum

// Extends the sequence v0, v1, v2 (equally spaced, v2 at the border) by the parabola through
// their logarithms: out(k) = exp(l2 + k d + s k (k + 1) / 2), d = l2 − l1, s = l2 − 2 l1 + l0,
// for k = 1 .. band; leaves `out` untouched unless all three exceed `min_value` and s < 0.
// Values are capped at `max_value`.
template <typename Out>
void ExtendByLogParabola(double v0, double v1, double v2, double min_value, double max_value,
                         int band, Out out) {
  if (!(v0 > min_value && v1 > min_value && v2 > min_value)) return;
  const double l0 = std::log(v0), l1 = std::log(v1), l2 = std::log(v2);
  const double d = l2 - l1, s = l2 - 2.0 * l1 + l0;
  if (!(s < 0.0)) return;
  for (int k = 1; k <= band; ++k) {
    out(k, static_cast<float>(std::min(std::exp(l2 + k * d + 0.5 * s * k * (k + 1)), max_value)));
  }
}

}  // namespace

HeatmapInterpolator::HeatmapInterpolator(const float* map, int height, int width,
                                         const Affine2d& heatmap_from_image,
                                         HeatmapOutside outside) {
  Assign(map, height, width, heatmap_from_image, outside);
}

HeatmapInterpolator::HeatmapInterpolator(const HeatmapStack& heatmaps, int view, int joint,
                                         HeatmapOutside outside) {
  Assign(heatmaps, view, joint, outside);
}

void HeatmapInterpolator::Assign(const HeatmapStack& heatmaps, int view, int joint,
                                 HeatmapOutside outside) {
  Assign(heatmaps.map(view, joint), heatmaps.height(), heatmaps.width(),
         heatmaps.heatmap_from_image(view), outside);
}

void HeatmapInterpolator::Assign(const float* map, int height, int width,
                                 const Affine2d& heatmap_from_image, HeatmapOutside outside) {
  height_ = height;
  width_ = width;
  heatmap_from_image_ = heatmap_from_image;
  const bool extrapolate = outside == HeatmapOutside::kExtrapolate && height >= 3 && width >= 3;
  padding_ = kZeroBand + (extrapolate ? kExtrapolationBand : 0);
  const int padded_width = width + 2 * padding_;
  const size_t padded_size = static_cast<size_t>(height + 2 * padding_) * padded_width;
  // Resetting the whole buffer is simple and cheap once its pages are resident.
  padded_.assign(padded_size, 0.0f);
  interpolator_.reset();
  grid_.emplace(padded_.data(), -padding_, height + padding_, -padding_, width + padding_);
  interpolator_.emplace(*grid_);
  max_value_ = 0.0;
  for (int y = 0; y < height; ++y) {
    const float* row = map + static_cast<size_t>(y) * width;
    float* padded_row = padded_.data() + static_cast<size_t>(y + padding_) * padded_width + padding_;
    for (int x = 0; x < width; ++x) {
      // A non-finite value (corrupt input) reads as 0 rather than poisoning the interpolation.
      padded_row[x] = std::isfinite(row[x]) ? row[x] : 0.0f;
      max_value_ = std::max(max_value_, static_cast<double>(padded_row[x]));
    }
  }
  peak_value_ = max_value_;
  if (max_value_ <= 0.0) return;
  if (extrapolate) Extrapolate();

  // The largest sample of the padded buffer, then the interpolant's maximum near it: 5 × 5
  // probes 0.5 px apart over ±1 px, then 5 × 5 probes 0.125 px apart around the best (a peak
  // located to 1/16 px).
  int best_x = 0, best_y = 0;
  double best = -1.0;
  for (int y = -padding_; y < height + padding_; ++y) {
    const float* padded_row = padded_.data() + static_cast<size_t>(y + padding_) * padded_width;
    for (int x = -padding_; x < width + padding_; ++x) {
      if (padded_row[x + padding_] > best) {
        best = padded_row[x + padding_];
        best_x = x;
        best_y = y;
      }
    }
  }
  peak_value_ = std::max(max_value_, best);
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

void HeatmapInterpolator::Extrapolate() {
  const int padded_width = width_ + 2 * padding_;
  auto at = [&](int y, int x) -> float& {
    return padded_[static_cast<size_t>(y + padding_) * padded_width + x + padding_];
  };
  const double min_value = kExtrapolationMinFraction * max_value_;
  const double cap = 2.0 * max_value_;
  const int h = height_, w = width_, band = kExtrapolationBand;
  // Rows beyond the top and bottom edges, column by column.
  for (int x = 0; x < w; ++x) {
    ExtendByLogParabola(at(h - 3, x), at(h - 2, x), at(h - 1, x), min_value, cap, band,
                        [&](int k, float v) { at(h - 1 + k, x) = v; });
    ExtendByLogParabola(at(2, x), at(1, x), at(0, x), min_value, cap, band,
                        [&](int k, float v) { at(-k, x) = v; });
  }
  // Columns beyond the left and right edges, row by row (the new rows included: corners).
  for (int y = -band; y < h + band; ++y) {
    ExtendByLogParabola(at(y, w - 3), at(y, w - 2), at(y, w - 1), min_value, cap, band,
                        [&](int k, float v) { at(y, w - 1 + k) = v; });
    ExtendByLogParabola(at(y, 2), at(y, 1), at(y, 0), min_value, cap, band,
                        [&](int k, float v) { at(y, -k) = v; });
  }
}

}  // namespace orpose
