#include "solvers/triangulation.h"

#include <cmath>
#include <limits>
#include <string>

#include "Eigen/Dense"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"

namespace orpose {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// An observation with its pixel already undistorted to normalised coordinates.
struct NormalizedObservation {
  int view = 0;
  Eigen::Vector2d pixel;       // distorted image pixel (for reprojection errors)
  Eigen::Vector2d normalized;  // undistorted (x, y) with z = 1 in the camera frame
  double weight = 1.0;
};

absl::StatusOr<std::vector<NormalizedObservation>> Normalize(
    const std::vector<Camera>& cameras, const std::vector<Observation2D>& observations) {
  std::vector<NormalizedObservation> result;
  result.reserve(observations.size());
  for (const Observation2D& o : observations) {
    if (o.view < 0 || o.view >= static_cast<int>(cameras.size())) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "triangulation: observation of view %d, but there are %d cameras", o.view, cameras.size()));
    }
    if (!std::isfinite(o.weight) || o.weight < 0.0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "triangulation: view %d: expected a finite weight >= 0, found %g", o.view, o.weight));
    }
    if (!(o.weight > 0.0)) continue;
    // A pixel the lens model cannot undistort (a wild camera, a pixel far outside its image)
    // drops that view only, as a view that does not see the point.
    const absl::StatusOr<Eigen::Vector2d> normalized = cameras[o.view].TryUndistortPixel(o.pixel);
    if (!normalized.ok()) continue;
    result.push_back(NormalizedObservation{o.view, o.pixel, *normalized, o.weight});
  }
  return result;
}

absl::Status TooFewViews(int found) {
  return absl::InvalidArgumentError(absl::StrFormat(
      "triangulation: fewer than two views see the point (%d observation%s with positive weight)",
      found, found == 1 ? "" : "s"));
}

// Weighted homogeneous DLT. World points are conditioned as X = m + s X' (m, s: centroid and
// spread of the camera centres) so that the four columns have comparable scale.
absl::StatusOr<Eigen::Vector3d> Dlt(const std::vector<Camera>& cameras,
                                    const std::vector<NormalizedObservation>& observations) {
  const int n = static_cast<int>(observations.size());
  if (n < 2) return TooFewViews(n);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& o : observations) centroid += cameras[o.view].center_in_world;
  centroid /= n;
  double spread = 0.0;
  for (const auto& o : observations) {
    spread += (cameras[o.view].center_in_world - centroid).squaredNorm();
  }
  spread = std::sqrt(spread / n);
  if (!(spread > 1e-6)) spread = 1000.0;

  // The null vector of the stacked rows A is the eigenvector of AᵀA (4 × 4, no allocation)
  // with the smallest eigenvalue; the conditioning keeps AᵀA well scaled.
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  for (int i = 0; i < n; ++i) {
    const NormalizedObservation& o = observations[i];
    const Camera& camera = cameras[o.view];
    const Eigen::Matrix3d& r = camera.cam_from_world;
    const Eigen::Vector3d offset = centroid - camera.center_in_world;
    // x (r₃·(X − C)) − r₁·(X − C) = 0 and the same for y, with X = m + s X'.
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::RowVector3d row3 = o.normalized(axis) * r.row(2) - r.row(axis);
      Eigen::Vector4d row;
      row << o.weight * spread * row3.transpose(), o.weight * row3.dot(offset);
      normal.noalias() += row * row.transpose();
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(normal);
  const Eigen::Vector4d h = eigen.eigenvectors().col(0);
  if (eigen.info() != Eigen::Success || !(std::abs(h(3)) > 1e-12 * h.head<3>().norm())) {
    return absl::InvalidArgumentError(
        "triangulation: the rays are parallel (the point is at infinity)");
  }
  const Eigen::Vector3d point = centroid + spread * h.head<3>() / h(3);
  for (const auto& o : observations) {
    if (!(cameras[o.view].PointInCam(point).z() >= Camera::kMinDepthMm)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "triangulation: the point (%.1f, %.1f, %.1f) mm lands behind camera %d ('%s')",
          point.x(), point.y(), point.z(), o.view, cameras[o.view].name));
    }
  }
  return point;
}

double ReprojectionError(const Camera& camera, const Eigen::Vector3d& point,
                         const Eigen::Vector2d& pixel) {
  const std::optional<Eigen::Vector2d> projected = camera.Project(point);
  if (!projected) return kInfinity;
  return (*projected - pixel).norm();
}

struct Consensus {
  std::vector<int> inliers;  // indices into the observations
  double weighted_error = kInfinity;
};

Consensus Inliers(const std::vector<Camera>& cameras,
                  const std::vector<NormalizedObservation>& observations,
                  const Eigen::Vector3d& point, double threshold) {
  Consensus consensus;
  double error_sum = 0.0, weight_sum = 0.0;
  for (int i = 0; i < static_cast<int>(observations.size()); ++i) {
    const auto& o = observations[i];
    const double error = ReprojectionError(cameras[o.view], point, o.pixel);
    if (error <= threshold) {
      consensus.inliers.push_back(i);
      error_sum += o.weight * error;
      weight_sum += o.weight;
    }
  }
  if (weight_sum > 0.0) consensus.weighted_error = error_sum / weight_sum;
  return consensus;
}

std::vector<NormalizedObservation> Select(const std::vector<NormalizedObservation>& observations,
                                          const std::vector<int>& indices) {
  std::vector<NormalizedObservation> selected;
  selected.reserve(indices.size());
  for (int i : indices) selected.push_back(observations[i]);
  return selected;
}

}  // namespace

absl::StatusOr<Eigen::Vector3d> TriangulateDlt(const std::vector<Camera>& cameras,
                                               const std::vector<Observation2D>& observations) {
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<NormalizedObservation> normalized,
                          Normalize(cameras, observations));
  return Dlt(cameras, normalized);
}

absl::StatusOr<TriangulatedPoint> TriangulateRobust(
    const std::vector<Camera>& cameras, const std::vector<Observation2D>& observations,
    const RobustTriangulationOptions& options) {
  if (!(options.inlier_threshold_px > 0.0)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "triangulation: inlier_threshold_px: expected > 0, found %g", options.inlier_threshold_px));
  }
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<NormalizedObservation> normalized,
                          Normalize(cameras, observations));
  const int n = static_cast<int>(normalized.size());
  if (n < 2) return TooFewViews(n);

  // Every pair seeds a candidate; the most inliers wins, ties by the weighted error.
  Consensus best;
  std::vector<int> best_pair;
  absl::Status last_error = absl::OkStatus();
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      absl::StatusOr<Eigen::Vector3d> point = Dlt(cameras, Select(normalized, {i, j}));
      if (!point.ok()) {
        last_error = point.status();
        continue;
      }
      Consensus consensus = Inliers(cameras, normalized, *point, options.inlier_threshold_px);
      const bool better = consensus.inliers.size() > best.inliers.size() ||
                          (consensus.inliers.size() == best.inliers.size() &&
                           consensus.weighted_error < best.weighted_error);
      if (best_pair.empty() || better) {
        best = std::move(consensus);
        best_pair = {i, j};
      }
    }
  }
  if (best_pair.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("triangulation: no pair of views gives a valid point; last: ",
                     last_error.message()));
  }
  // A pair that does not even agree with itself: keep the pair (nothing better exists).
  std::vector<int> inliers = best.inliers.size() >= 2 ? best.inliers : best_pair;
  ORPOSE_ASSIGN_OR_RETURN(Eigen::Vector3d point, Dlt(cameras, Select(normalized, inliers)));
  // One more round from the consensus point.
  const Consensus refined = Inliers(cameras, normalized, point, options.inlier_threshold_px);
  if (refined.inliers.size() >= 2 && refined.inliers != inliers) {
    absl::StatusOr<Eigen::Vector3d> refined_point = Dlt(cameras, Select(normalized, refined.inliers));
    if (refined_point.ok()) {
      point = *refined_point;
      inliers = refined.inliers;
    }
  }

  TriangulatedPoint result;
  result.point_in_world = point;
  double error_sum = 0.0;
  for (int i : inliers) {
    result.inlier_views.push_back(normalized[i].view);
    error_sum += ReprojectionError(cameras[normalized[i].view], point, normalized[i].pixel);
  }
  result.mean_reprojection_error_px = error_sum / inliers.size();
  return result;
}

std::vector<Observation2D> PeakObservations(const HeatmapStack& heatmaps, int joint,
                                            PeakRefinement refinement) {
  std::vector<Observation2D> observations;
  for (int v = 0; v < heatmaps.views(); ++v) {
    const HeatmapPeak peak = FindPeak(heatmaps, v, joint, refinement);
    if (!std::isfinite(peak.value) || !(peak.value > 0.0) || !peak.pixel_in_image.allFinite()) {
      continue;
    }
    observations.push_back(Observation2D{v, peak.pixel_in_image, peak.value});
  }
  return observations;
}

}  // namespace orpose
