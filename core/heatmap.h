#ifndef ORPOSE_CORE_HEATMAP_H_
#define ORPOSE_CORE_HEATMAP_H_

#include <cmath>
#include <cstddef>
#include <vector>

#include "Eigen/Core"

namespace orpose {

using Affine2d = Eigen::Matrix<double, 2, 3>;

// Heatmaps of V views × J joints, each H × W floats, stored [V][J][H][W] row-major.
// Per view a 2×3 affine heatmap_from_image maps image pixels to heatmap pixels (the crop);
// heatmap pixel centres sit at integer coordinates (x in [0, W-1], y in [0, H-1]).
class HeatmapStack {
 public:
  HeatmapStack() = default;
  // All values zero, every affine the identity.
  HeatmapStack(int views, int joints, int height, int width);

  int views() const { return views_; }
  int joints() const { return joints_; }
  int height() const { return height_; }
  int width() const { return width_; }
  bool empty() const { return values_.empty(); }

  std::vector<float>& values() { return values_; }
  const std::vector<float>& values() const { return values_; }
  float* map(int view, int joint) { return values_.data() + Offset(view, joint); }
  const float* map(int view, int joint) const { return values_.data() + Offset(view, joint); }
  float at(int view, int joint, int y, int x) const { return map(view, joint)[y * width_ + x]; }
  float& at(int view, int joint, int y, int x) { return map(view, joint)[y * width_ + x]; }

  const Affine2d& heatmap_from_image(int view) const { return heatmap_from_image_[view]; }
  void set_heatmap_from_image(int view, const Affine2d& affine) {
    heatmap_from_image_[view] = affine;
  }
  Eigen::Vector2d ImageToHeatmap(int view, const Eigen::Vector2d& pixel_in_image) const;
  Eigen::Vector2d HeatmapToImage(int view, const Eigen::Vector2d& pixel_in_heatmap) const;

  // Bilinear interpolation of the map padded with zeros: grid values outside the map are 0,
  // so the value falls to 0 over the one-pixel band around the map and is 0 beyond it.
  double Sample(int view, int joint, double x, double y) const;
  double SampleImage(int view, int joint, const Eigen::Vector2d& pixel_in_image) const;

 private:
  size_t Offset(int view, int joint) const {
    return (static_cast<size_t>(view) * joints_ + joint) * height_ * width_;
  }

  int views_ = 0, joints_ = 0, height_ = 0, width_ = 0;
  std::vector<float> values_;
  std::vector<Affine2d> heatmap_from_image_;
};

// How FindPeak refines the integer argmax along each axis (only where both neighbours exist).
enum class PeakRefinement {
  // A quarter pixel towards the larger neighbour, as SimpleBaseline's get_final_preds does
  // (the reference's evaluation; PCKh uses it).
  kQuarterPixel,
  // The vertex of the parabola through the logarithms of the peak and its two neighbours:
  // exact for a Gaussian blob; falls back to kQuarterPixel where a neighbour is <= 0.
  kGaussian,
};

// The 2D maximum of one map: integer argmax (first in row-major order on ties), then the
// sub-pixel refinement, mapped back to image pixels.
struct HeatmapPeak {
  Eigen::Vector2d pixel_in_heatmap;
  Eigen::Vector2d pixel_in_image;
  double value = 0.0;  // the map's maximum value
};
HeatmapPeak FindPeak(const HeatmapStack& heatmaps, int view, int joint,
                     PeakRefinement refinement = PeakRefinement::kQuarterPixel);

// Inline: the grid solvers and the fusion call these in their inner loops.
inline Eigen::Vector2d HeatmapStack::ImageToHeatmap(int view,
                                                    const Eigen::Vector2d& pixel_in_image) const {
  const Affine2d& a = heatmap_from_image_[view];
  return a.leftCols<2>() * pixel_in_image + a.col(2);
}

inline double HeatmapStack::Sample(int view, int joint, double x, double y) const {
  // Written so that NaN coordinates also give 0.
  if (!(x > -1.0 && x < width_ && y > -1.0 && y < height_)) return 0.0;
  const double fx = std::floor(x), fy = std::floor(y);
  const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  const double ax = x - fx, ay = y - fy;
  const float* m = map(view, joint);
  const bool in_x0 = x0 >= 0, in_x1 = x0 + 1 < width_;
  const bool in_y0 = y0 >= 0, in_y1 = y0 + 1 < height_;
  double top = 0.0, bottom = 0.0;
  if (in_y0) {
    const float* row = m + static_cast<size_t>(y0) * width_;
    top = (in_x0 ? (1.0 - ax) * row[x0] : 0.0) + (in_x1 ? ax * row[x0 + 1] : 0.0);
  }
  if (in_y1) {
    const float* row = m + static_cast<size_t>(y0 + 1) * width_;
    bottom = (in_x0 ? (1.0 - ax) * row[x0] : 0.0) + (in_x1 ? ax * row[x0 + 1] : 0.0);
  }
  return (1.0 - ay) * top + ay * bottom;
}

inline double HeatmapStack::SampleImage(int view, int joint,
                                        const Eigen::Vector2d& pixel_in_image) const {
  const Eigen::Vector2d p = ImageToHeatmap(view, pixel_in_image);
  return Sample(view, joint, p.x(), p.y());
}

}  // namespace orpose

#endif  // ORPOSE_CORE_HEATMAP_H_
