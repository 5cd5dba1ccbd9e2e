#ifndef ORPOSE_CORE_CAMERA_H_
#define ORPOSE_CORE_CAMERA_H_

#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace orpose {

// Lens distortion applied to normalised coordinates (x, y) = (X_cam / Z_cam, Y_cam / Z_cam),
// r² = x² + y², radial = 1 + k1 r² + k2 r⁴ + k3 r⁶:
//   kOpenCv: x' = x·radial + 2 p1 x y + p2 (r² + 2x²),  y' = y·radial + p1 (r² + 2y²) + 2 p2 x y
//   kH36m:   t = p1 y + p2 x;  x' = x (radial + t) + p2 r²,  y' = y (radial + t) + p1 r²
//            (Human3.6M's own formula, which is not OpenCV's)
enum class Distortion { kNone, kOpenCv, kH36m };

absl::StatusOr<Distortion> ParseDistortion(std::string_view name);  // "none"|"opencv"|"h36m"
std::string_view DistortionName(Distortion distortion);

// A calibrated pinhole camera: point_in_cam = cam_from_world (X − center_in_world),
// pixel = (fx x' + cx, fy y' + cy) with (x', y') the distorted normalised coordinates.
// Millimetres in 3D, pixels in 2D. A point with Z_cam < kMinDepthMm is "invalid".
struct Camera {
  static constexpr double kMinDepthMm = 1.0;

  std::string name;
  Eigen::Matrix3d cam_from_world = Eigen::Matrix3d::Identity();  // R
  Eigen::Vector3d center_in_world = Eigen::Vector3d::Zero();     // T, mm
  double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0;                 // pixels
  int width = 0, height = 0;                                     // image size, pixels
  Distortion distortion = Distortion::kNone;
  double k1 = 0.0, k2 = 0.0, k3 = 0.0, p1 = 0.0, p2 = 0.0;

  // Bounds on values a real camera can have (Validate).
  static constexpr double kMaxFocalPx = 1e6;
  static constexpr double kMaxCenterMm = 1e8;  // 100 km
  static constexpr double kMaxRadialCoefficient = 1e3;
  static constexpr double kMaxTangentialCoefficient = 10.0;

  // Finite values, orthonormal rotation with det +1, 0 < fx, fy <= kMaxFocalPx,
  // width, height > 0, the principal point within one image size of the image's centre ± half
  // (|cx − W/2| <= 1.5 W, same for cy), |center_in_world| <= kMaxCenterMm per axis, distortion
  // coefficients within kMaxRadialCoefficient / kMaxTangentialCoefficient.
  absl::Status Validate() const;

  template <typename T>
  void DistortNormalized(const T& x, const T& y, T* xd, T* yd) const {
    const T r2 = x * x + y * y;
    const T radial = T(1.0) + r2 * (T(k1) + r2 * (T(k2) + r2 * T(k3)));
    switch (distortion) {
      case Distortion::kNone:
        *xd = x;
        *yd = y;
        return;
      case Distortion::kOpenCv:
        *xd = x * radial + T(2.0 * p1) * x * y + T(p2) * (r2 + T(2.0) * x * x);
        *yd = y * radial + T(p1) * (r2 + T(2.0) * y * y) + T(2.0 * p2) * x * y;
        return;
      case Distortion::kH36m: {
        const T tangential = T(p1) * y + T(p2) * x;
        *xd = x * (radial + tangential) + T(p2) * r2;
        *yd = y * (radial + tangential) + T(p1) * r2;
        return;
      }
    }
    *xd = x;
    *yd = y;
  }

  // Templated so that Ceres autodiff can use it: writes the pixel of a world point and
  // returns false (pixel untouched) when the point is behind the camera.
  template <typename T>
  bool ProjectToPixel(const T* point_in_world, T* pixel) const {
    T point_in_cam[3];
    for (int r = 0; r < 3; ++r) {
      point_in_cam[r] = T(0.0);
      for (int c = 0; c < 3; ++c) {
        point_in_cam[r] += T(cam_from_world(r, c)) * (point_in_world[c] - T(center_in_world[c]));
      }
    }
    if (!(point_in_cam[2] >= T(kMinDepthMm))) return false;
    const T x = point_in_cam[0] / point_in_cam[2];
    const T y = point_in_cam[1] / point_in_cam[2];
    T xd, yd;
    DistortNormalized(x, y, &xd, &yd);
    pixel[0] = T(fx) * xd + T(cx);
    pixel[1] = T(fy) * yd + T(cy);
    return true;
  }

  // std::nullopt when the point is behind the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_in_world) const;
  Eigen::Vector3d PointInCam(const Eigen::Vector3d& point_in_world) const;
  bool IsInImage(const Eigen::Vector2d& pixel) const;  // 0 <= u <= width-1, same for v

  // Inverts the distortion (Gauss–Newton on the exact model, started at the distorted
  // coordinates, converged when the model reproduces the pixel to 1e-10 in normalised
  // coordinates): normalised undistorted (x, y). (NaN, NaN) when it does not converge or the
  // pixel is not finite; TryUndistortPixel() reports that as a Status instead.
  Eigen::Vector2d UndistortPixel(const Eigen::Vector2d& pixel) const;
  absl::StatusOr<Eigen::Vector2d> TryUndistortPixel(const Eigen::Vector2d& pixel) const;
  // Unit direction in the world frame of the ray from the camera centre through the pixel;
  // NaN when the undistortion fails.
  Eigen::Vector3d RayDirectionInWorld(const Eigen::Vector2d& pixel) const;
  // d(x', y') / d(x, y) of DistortNormalized at (x, y), row-major [dxd/dx dxd/dy; dyd/dx dyd/dy].
  Eigen::Matrix2d DistortionJacobian(double x, double y) const;
};

// One calibration: the cameras of a capture (a subject's session, a studio setup), named.
// The rigs of one dataset have the same number of cameras, in the same view order.
struct CameraRig {
  std::string name;
  std::vector<Camera> cameras;
};

// Inline: called in hot loops by the grid solvers and the fusion.
inline Eigen::Vector3d Camera::PointInCam(const Eigen::Vector3d& point_in_world) const {
  return cam_from_world * (point_in_world - center_in_world);
}

inline std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& point_in_world) const {
  Eigen::Vector2d pixel;
  if (!ProjectToPixel(point_in_world.data(), pixel.data())) return std::nullopt;
  return pixel;
}

inline bool Camera::IsInImage(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= 0.0 && pixel.x() <= width - 1.0 && pixel.y() >= 0.0 &&
         pixel.y() <= height - 1.0;
}

}  // namespace orpose

#endif  // ORPOSE_CORE_CAMERA_H_
