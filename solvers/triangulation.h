#ifndef ORPOSE_SOLVERS_TRIANGULATION_H_
#define ORPOSE_SOLVERS_TRIANGULATION_H_

#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/camera.h"
#include "core/heatmap.h"

namespace orpose {

// One 2D detection of a point in one view.
struct Observation2D {
  int view = 0;
  Eigen::Vector2d pixel;  // distorted image pixel
  double weight = 1.0;    // confidence, >= 0
};

// Weighted linear (DLT) triangulation: each observation's pixel is undistorted through the
// camera model and contributes its two rows of x × (P X) = 0, scaled by its weight, to a
// homogeneous least-squares system (world coordinates conditioned by the camera centres'
// centroid and spread) solved as the smallest eigenvector of AᵀA. An observation whose pixel
// cannot be undistorted is left out (that view only). Fails when fewer than two usable
// observations have positive weight, the rays are parallel, or the point lands behind a
// camera used.
absl::StatusOr<Eigen::Vector3d> TriangulateDlt(const std::vector<Camera>& cameras,
                                               const std::vector<Observation2D>& observations);

// Robust to one (or more) wrong views: DLT on every pair of views, the pair whose point has
// the most views within `inlier_threshold_px` (ties: lowest weighted reprojection error)
// seeds the consensus, and the final point is the DLT of its inliers.
struct RobustTriangulationOptions {
  double inlier_threshold_px = 25.0;  // reprojection error for a view to agree, image pixels
};
struct TriangulatedPoint {
  Eigen::Vector3d point_in_world;
  std::vector<int> inlier_views;
  double mean_reprojection_error_px = 0.0;
};
absl::StatusOr<TriangulatedPoint> TriangulateRobust(
    const std::vector<Camera>& cameras, const std::vector<Observation2D>& observations,
    const RobustTriangulationOptions& options);

// The heatmap peak of `joint` in every view, weighted by the peak value; views whose peak
// value is 0 (or not finite) are left out.
std::vector<Observation2D> PeakObservations(
    const HeatmapStack& heatmaps, int joint,
    PeakRefinement refinement = PeakRefinement::kQuarterPixel);

}  // namespace orpose

#endif  // ORPOSE_SOLVERS_TRIANGULATION_H_
