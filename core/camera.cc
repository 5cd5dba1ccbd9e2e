#include "core/camera.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "Eigen/Dense"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace orpose {
namespace {

constexpr double kUndistortTolerance = 1e-10;  // normalised coordinates
constexpr int kUndistortMaxIterations = 100;

bool AllFinite(const Camera& c) {
  return c.cam_from_world.allFinite() && c.center_in_world.allFinite() && std::isfinite(c.fx) &&
         std::isfinite(c.fy) && std::isfinite(c.cx) && std::isfinite(c.cy) &&
         std::isfinite(c.k1) && std::isfinite(c.k2) && std::isfinite(c.k3) &&
         std::isfinite(c.p1) && std::isfinite(c.p2);
}

}  // namespace

absl::StatusOr<Distortion> ParseDistortion(std::string_view name) {
  if (name == "none") return Distortion::kNone;
  if (name == "opencv") return Distortion::kOpenCv;
  if (name == "h36m") return Distortion::kH36m;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown distortion model '", std::string(name), "'; known: none, opencv, h36m"));
}

std::string_view DistortionName(Distortion distortion) {
  switch (distortion) {
    case Distortion::kNone:
      return "none";
    case Distortion::kOpenCv:
      return "opencv";
    case Distortion::kH36m:
      return "h36m";
  }
  return "unknown";
}

absl::Status Camera::Validate() const {
  const std::string who = absl::StrCat("camera '", name, "': ");
  if (!AllFinite(*this)) {
    return absl::InvalidArgumentError(absl::StrCat(who, "expected finite parameters, found NaN/Inf"));
  }
  const double orthonormality =
      (cam_from_world * cam_from_world.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormality > 1e-6) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%scam_from_world: expected an orthonormal rotation, found |R Rᵀ − I|max = %g", who,
        orthonormality));
  }
  const double det = cam_from_world.determinant();
  if (det < 0.0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%scam_from_world: expected a rotation with det +1, found det %g (a reflection)", who, det));
  }
  if (!(fx > 0.0) || !(fy > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%sexpected fx, fy > 0, found fx = %g, fy = %g", who, fx, fy));
  }
  if (width <= 0 || height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%sexpected image size > 0, found %d x %d", who, width, height));
  }
  // Values no real camera has (a bit flip, a unit mistake): refused rather than projected.
  if (fx > kMaxFocalPx || fy > kMaxFocalPx) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%sexpected fx, fy <= %g pixels, found fx = %g, fy = %g", who, kMaxFocalPx, fx, fy));
  }
  if (std::abs(cx - 0.5 * width) > 1.5 * width || std::abs(cy - 0.5 * height) > 1.5 * height) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%sexpected the principal point within one image size of the %d x %d image, found "
        "(cx, cy) = (%g, %g)",
        who, width, height, cx, cy));
  }
  if (center_in_world.cwiseAbs().maxCoeff() > kMaxCenterMm) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%scenter_in_world: expected coordinates within ±%g mm, found (%g, %g, %g)", who,
        kMaxCenterMm, center_in_world.x(), center_in_world.y(), center_in_world.z()));
  }
  const double radial = std::max({std::abs(k1), std::abs(k2), std::abs(k3)});
  const double tangential = std::max(std::abs(p1), std::abs(p2));
  if (radial > kMaxRadialCoefficient || tangential > kMaxTangentialCoefficient) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%sexpected |k1|, |k2|, |k3| <= %g and |p1|, |p2| <= %g, found k = (%g, %g, %g), "
        "p = (%g, %g)",
        who, kMaxRadialCoefficient, kMaxTangentialCoefficient, k1, k2, k3, p1, p2));
  }
  return absl::OkStatus();
}

Eigen::Matrix2d Camera::DistortionJacobian(double x, double y) const {
  Eigen::Matrix2d jacobian = Eigen::Matrix2d::Identity();
  if (distortion == Distortion::kNone) return jacobian;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);  // d radial / d r²
  if (distortion == Distortion::kOpenCv) {
    jacobian(0, 0) = radial + 2.0 * x * x * dradial_dr2 + 2.0 * p1 * y + 6.0 * p2 * x;
    jacobian(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
    jacobian(1, 0) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
    jacobian(1, 1) = radial + 2.0 * y * y * dradial_dr2 + 6.0 * p1 * y + 2.0 * p2 * x;
  } else {
    const double tangential = p1 * y + p2 * x;
    jacobian(0, 0) = radial + tangential + x * (2.0 * x * dradial_dr2 + p2) + 2.0 * p2 * x;
    jacobian(0, 1) = x * (2.0 * y * dradial_dr2 + p1) + 2.0 * p2 * y;
    jacobian(1, 0) = y * (2.0 * x * dradial_dr2 + p2) + 2.0 * p1 * x;
    jacobian(1, 1) = radial + tangential + y * (2.0 * y * dradial_dr2 + p1) + 2.0 * p1 * y;
  }
  return jacobian;
}

absl::StatusOr<Eigen::Vector2d> Camera::TryUndistortPixel(const Eigen::Vector2d& pixel) const {
  if (!pixel.allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera '", name, "': cannot undistort a non-finite pixel"));
  }
  const Eigen::Vector2d target((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (distortion == Distortion::kNone) return target;
  // Gauss–Newton on D(x) = target with step halving when the residual grows.
  Eigen::Vector2d point = target;
  auto residual_at = [&](const Eigen::Vector2d& p) {
    Eigen::Vector2d distorted;
    DistortNormalized(p.x(), p.y(), &distorted.x(), &distorted.y());
    return Eigen::Vector2d(distorted - target);
  };
  Eigen::Vector2d residual = residual_at(point);
  for (int iteration = 0; iteration < kUndistortMaxIterations; ++iteration) {
    if (residual.norm() <= kUndistortTolerance) return point;
    const Eigen::Matrix2d jacobian = DistortionJacobian(point.x(), point.y());
    const double det = jacobian.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-14) break;
    const Eigen::Vector2d step = jacobian.inverse() * residual;
    double scale = 1.0;
    bool improved = false;
    for (int halving = 0; halving < 30; ++halving, scale *= 0.5) {
      const Eigen::Vector2d candidate = point - scale * step;
      const Eigen::Vector2d candidate_residual = residual_at(candidate);
      if (candidate_residual.allFinite() && candidate_residual.norm() < residual.norm()) {
        point = candidate;
        residual = candidate_residual;
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  if (residual.norm() <= kUndistortTolerance) return point;
  return absl::InvalidArgumentError(absl::StrFormat(
      "camera '%s': undistortion of pixel (%g, %g) did not converge (model '%s', residual %g "
      "in normalised coordinates after Gauss-Newton); the pixel is likely outside the range "
      "where the distortion is invertible",
      name, pixel.x(), pixel.y(), std::string(DistortionName(distortion)), residual.norm()));
}

Eigen::Vector2d Camera::UndistortPixel(const Eigen::Vector2d& pixel) const {
  absl::StatusOr<Eigen::Vector2d> result = TryUndistortPixel(pixel);
  if (!result.ok()) return Eigen::Vector2d::Constant(std::nan(""));
  return *result;
}

Eigen::Vector3d Camera::RayDirectionInWorld(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d normalized = UndistortPixel(pixel);
  const Eigen::Vector3d direction_in_cam(normalized.x(), normalized.y(), 1.0);
  return (cam_from_world.transpose() * direction_in_cam).normalized();
}

}  // namespace orpose
