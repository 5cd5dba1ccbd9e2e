#ifndef ORPOSE_FACTORS_HEATMAP_FACTOR_H_
#define ORPOSE_FACTORS_HEATMAP_FACTOR_H_

#include <cmath>
#include <optional>
#include <vector>

#include "ceres/autodiff_cost_function.h"
#include "ceres/cubic_interpolation.h"
#include "core/camera.h"
#include "core/heatmap.h"

namespace orpose {

// What the heatmap term reads outside the map.
//   kZero: 0, as DESIGN.md states for sampling.
//   kExtrapolate: the blobs cut by the map's border continue: along each row and column the
//     last three samples are extended by the parabola through their logarithms (exact for a
//     Gaussian blob) over kExtrapolationBand pixels, where those samples exceed 2 % of the
//     map's maximum and the parabola is concave; 0 elsewhere and beyond the band.
enum class HeatmapOutside { kZero, kExtrapolate };

// One heatmap (H × W, heatmap pixel centres at integer coordinates) made continuous by
// ceres::BiCubicInterpolator over a ceres::Grid2D. The map is copied into a padded buffer whose
// border is filled according to HeatmapOutside and ends in kZeroBand zeros; Grid2D repeats its
// boundary values beyond that, so the interpolated value is 0 far outside the map, and the
// surface is C¹ across the map's edge.
class HeatmapInterpolator {
 public:
  static constexpr int kZeroBand = 2;
  static constexpr int kExtrapolationBand = 6;

  // `map` holds height × width values row-major; `heatmap_from_image` is the view's crop.
  HeatmapInterpolator(const float* map, int height, int width, const Affine2d& heatmap_from_image,
                      HeatmapOutside outside = HeatmapOutside::kZero);
  HeatmapInterpolator(const HeatmapStack& heatmaps, int view, int joint,
                      HeatmapOutside outside = HeatmapOutside::kZero);
  HeatmapInterpolator(const HeatmapInterpolator&) = delete;
  HeatmapInterpolator& operator=(const HeatmapInterpolator&) = delete;

  // Replaces the map, reusing the storage (a solver keeps its interpolators across frames).
  void Assign(const float* map, int height, int width, const Affine2d& heatmap_from_image,
              HeatmapOutside outside = HeatmapOutside::kZero);
  void Assign(const HeatmapStack& heatmaps, int view, int joint,
              HeatmapOutside outside = HeatmapOutside::kZero);

  int height() const { return height_; }
  int width() const { return width_; }
  double max_value() const { return max_value_; }  // the map's largest sample (>= 0)
  // The interpolant's maximum, searched within one pixel of the largest sample of the padded
  // buffer (>= max_value): between samples the bicubic surface rises above the samples near an
  // off-grid peak, and an extrapolated blob may peak outside the map.
  double peak_value() const { return peak_value_; }
  const Affine2d& heatmap_from_image() const { return heatmap_from_image_; }

  // The bicubic value at heatmap pixel (x, y); T is double or a ceres::Jet.
  // Beyond the padding the surface is 0 and flat, so a coordinate is first clamped to just
  // outside it: same value and derivative, and Ceres' floor-to-int of a huge or NaN coordinate
  // (a point near a camera's plane, a wild affine) never overflows.
  template <typename T>
  T Sample(const T& x, const T& y) const {
    T value;
    interpolator_->Evaluate(ClampToGrid(y, height_), ClampToGrid(x, width_), &value);
    return value;
  }

  // Image pixel → heatmap pixel through the crop affine.
  template <typename T>
  void ImageToHeatmap(const T* pixel_in_image, T* pixel_in_heatmap) const {
    for (int r = 0; r < 2; ++r) {
      pixel_in_heatmap[r] = T(heatmap_from_image_(r, 0)) * pixel_in_image[0] +
                            T(heatmap_from_image_(r, 1)) * pixel_in_image[1] +
                            T(heatmap_from_image_(r, 2));
    }
  }

 private:
  using Grid = ceres::Grid2D<float, 1>;

  // c within [−padding − 2, size + padding + 1]; NaN becomes the low end.
  template <typename T>
  T ClampToGrid(const T& c, int size) const {
    const double low = -padding_ - 2.0, high = size + padding_ + 1.0;
    if (!(c >= T(low))) return T(low);
    if (c > T(high)) return T(high);
    return c;
  }

  // Continues cut blobs into the border (HeatmapOutside::kExtrapolate).
  void Extrapolate();

  int height_ = 0, width_ = 0;
  int padding_ = kZeroBand;  // border width on every side, pixels
  Affine2d heatmap_from_image_;
  std::vector<float> padded_;  // (height + 2 padding_) × (width + 2 padding_), row-major
  double max_value_ = 0.0;
  double peak_value_ = 0.0;
  // Rebuilt by Assign (Grid2D keeps a pointer into padded_; the interpolator a reference to
  // grid_), which is why the class is neither copyable nor movable.
  std::optional<Grid> grid_;
  std::optional<ceres::BiCubicInterpolator<Grid>> interpolator_;
};

// The continuous version of the PSM unary: the heatmap read at the joint's projection
// through the full camera model (distortion included) and the crop affine.
//
//   h   = clamp(bicubic(A π(X)), 0, h_max)       A: heatmap_from_image, π: Camera projection
//   u   = −2 log((h + ε) / (h_max + ε)),  ε = floor · h_max
//   r   = sqrt(u + δ) − sqrt(δ),           δ = kDelta
//
// h_max is the interpolant's maximum (HeatmapInterpolator::peak_value; using the largest
// sample instead would leave a flat top of up to a pixel where the surface overshoots it).
// For a Gaussian map h = h_max exp(−d²/2σ²) (d in heatmap
// pixels) this gives u ≈ d²/σ², so r ≈ d/σ: a reprojection error in units of the blob's
// width that never needs a peak to be extracted. r is 0 at the map's maximum, smooth there
// (δ removes the square root's infinite slope) and bounded by sqrt(−2 log(floor) + δ) far
// from the blob, outside the map and behind the camera: the term is robust by construction.
// Behind the camera (no pixel) the residual is that bound with a zero Jacobian, so the
// optimiser is never handed a failed evaluation. Parameter: the joint (3, world mm).
class HeatmapFactor {
 public:
  static constexpr double kDelta = 1e-4;
  static constexpr double kDefaultFloor = 1e-3;

  // `camera` and `heatmap` must outlive the cost function; heatmap.peak_value() > 0.
  HeatmapFactor(const Camera* camera, const HeatmapInterpolator* heatmap,
                double floor = kDefaultFloor)
      : camera_(camera),
        heatmap_(heatmap),
        epsilon_(floor * heatmap->peak_value()),
        log_top_(std::log(heatmap->peak_value() + floor * heatmap->peak_value())),
        bound_(std::sqrt(-2.0 * std::log(floor / (1.0 + floor)) + kDelta) - std::sqrt(kDelta)) {}

  template <typename T>
  bool operator()(const T* const joint_in_world, T* residual) const {
    using std::log;
    using std::sqrt;
    T pixel_in_image[2];
    if (!camera_->ProjectToPixel(joint_in_world, pixel_in_image)) {
      residual[0] = T(bound_);
      return true;
    }
    T pixel_in_heatmap[2];
    heatmap_->ImageToHeatmap(pixel_in_image, pixel_in_heatmap);
    T h = heatmap_->Sample(pixel_in_heatmap[0], pixel_in_heatmap[1]);
    if (h < T(0.0)) h = T(0.0);
    const T h_max(heatmap_->peak_value());
    if (h > h_max) h = h_max;
    T u = T(-2.0) * (log(h + T(epsilon_)) - T(log_top_));
    if (u < T(0.0)) u = T(0.0);
    residual[0] = sqrt(u + T(kDelta)) - T(std::sqrt(kDelta));
    return true;
  }

  // The residual far from the blob (also outside the map and behind the camera).
  double bound() const { return bound_; }

  static ceres::CostFunction* Create(const Camera* camera, const HeatmapInterpolator* heatmap,
                                     double floor = kDefaultFloor) {
    return new ceres::AutoDiffCostFunction<HeatmapFactor, 1, 3>(
        new HeatmapFactor(camera, heatmap, floor));
  }

 private:
  const Camera* const camera_;
  const HeatmapInterpolator* const heatmap_;
  const double epsilon_;  // ε = floor · h_max
  const double log_top_;  // log(h_max + ε)
  const double bound_;
};

}  // namespace orpose

#endif  // ORPOSE_FACTORS_HEATMAP_FACTOR_H_
