#ifndef ORPOSE_SOLVERS_TRIANGULATE_SOLVER_H_
#define ORPOSE_SOLVERS_TRIANGULATE_SOLVER_H_

#include <memory>

#include "absl/status/statusor.h"
#include "io/config.h"
#include "solvers/pose_solver.h"

namespace orpose {

// `triangulate`: per joint, the heatmap maximum of every view (weighted by its value) is
// undistorted and triangulated by weighted DLT inside a view-pair consensus
// (solvers/triangulation.h), so one wrong view is voted out. Confidence = the mean peak value of
// the inlier views. Options:
//   inlier_threshold_px: 25   # reprojection error for a view to join the consensus, image px
//   min_peak_value: 0.0       # views whose peak is at most this are left out
//   peak_refinement: quarter_pixel   # or gaussian: sub-pixel peak (core/heatmap.h FindPeak);
//                                    # quarter_pixel is what SimpleBaseline-style evaluators use
//   observations: auto   # keypoints | heatmap_peaks (solvers/pose_solver.h ObservationSource):
//                        # with keypoints each view's detected keypoint is used, weighted by its
//                        # confidence (min_peak_value then bounds the confidence)
absl::StatusOr<std::unique_ptr<PoseSolver>> CreateTriangulateSolver(const ConfigNode& options);

}  // namespace orpose

#endif  // ORPOSE_SOLVERS_TRIANGULATE_SOLVER_H_
