#include "solvers/triangulate_solver.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "solvers/triangulation.h"

namespace orpose {
namespace {

// The detected keypoint of `joint` in every view, weighted by its confidence.
std::vector<Observation2D> KeypointObservations(const Keypoints& keypoints, int joint) {
  std::vector<Observation2D> observations;
  for (int view = 0; view < static_cast<int>(keypoints.size()); ++view) {
    const Eigen::Vector3d keypoint = keypoints[view].col(joint);
    if (IsDetected(keypoint)) observations.push_back({view, keypoint.head<2>(), keypoint.z()});
  }
  return observations;
}

class TriangulateSolver : public PoseSolver {
 public:
  TriangulateSolver(const RobustTriangulationOptions& options, double min_peak_value,
                    PeakRefinement refinement, ObservationSource source)
      : options_(options),
        min_peak_value_(min_peak_value),
        refinement_(refinement),
        source_(source) {}

  absl::StatusOr<SolveResult> Solve(const PoseProblem& problem) override {
    const auto start = std::chrono::steady_clock::now();
    const HeatmapStack& heatmaps = problem.frame.heatmaps;
    ORPOSE_ASSIGN_OR_RETURN(
        const bool use_keypoints,
        UseKeypoints(source_, problem.frame, absl::StrCat("triangulate: frame ",
                                                          problem.frame.index)));
    const int num_joints = problem.skeleton.num_joints();
    SolveResult result;
    result.pose.joints.resize(3, num_joints);
    result.pose.confidence.resize(num_joints);
    for (int joint = 0; joint < num_joints; ++joint) {
      std::vector<Observation2D> observations;
      const std::vector<Observation2D> all =
          use_keypoints ? KeypointObservations(problem.frame.keypoints, joint)
                        : PeakObservations(heatmaps, joint, refinement_);
      for (const Observation2D& observation : all) {
        if (observation.weight > min_peak_value_) observations.push_back(observation);
      }
      absl::StatusOr<TriangulatedPoint> point =
          TriangulateRobust(problem.cameras, observations, options_);
      if (!point.ok()) {
        return absl::FailedPreconditionError(
            absl::StrCat("frame ", problem.frame.index, ": joint '",
                         problem.skeleton.joint_names[joint], "': ", point.status().message()));
      }
      result.pose.joints.col(joint) = point->point_in_world;
      double confidence = 0.0;
      for (int view : point->inlier_views) {
        for (const Observation2D& observation : observations) {
          if (observation.view == view) confidence += observation.weight;
        }
      }
      result.pose.confidence(joint) =
          point->inlier_views.empty() ? 0.0 : confidence / point->inlier_views.size();
    }
    result.summary.time_ms = std::chrono::duration<double, std::milli>(
                                 std::chrono::steady_clock::now() - start)
                                 .count();
    return result;
  }

 private:
  const RobustTriangulationOptions options_;
  const double min_peak_value_;
  const PeakRefinement refinement_;
  const ObservationSource source_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<PoseSolver>> CreateTriangulateSolver(const ConfigNode& options) {
  RobustTriangulationOptions triangulation;
  double min_peak_value = 0.0;
  ORPOSE_RETURN_IF_ERROR(
      options.GetInRange("inlier_threshold_px", 0.1, 1e6, &triangulation.inlier_threshold_px));
  ORPOSE_RETURN_IF_ERROR(options.GetInRange("min_peak_value", 0.0, 1e6, &min_peak_value));
  std::string peak_refinement = "quarter_pixel";
  ORPOSE_RETURN_IF_ERROR(
      options.GetEnum("peak_refinement", {"quarter_pixel", "gaussian"}, &peak_refinement));
  std::string observations = "auto";
  ORPOSE_RETURN_IF_ERROR(options.GetEnum(
      "observations", {std::begin(kObservationSourceNames), std::end(kObservationSourceNames)},
      &observations));
  ORPOSE_RETURN_IF_ERROR(options.CheckNoUnknownKeys());
  ORPOSE_ASSIGN_OR_RETURN(const ObservationSource source, ParseObservationSource(observations));
  return std::make_unique<TriangulateSolver>(
      triangulation, min_peak_value,
      peak_refinement == "gaussian" ? PeakRefinement::kGaussian : PeakRefinement::kQuarterPixel,
      source);
}

}  // namespace orpose
