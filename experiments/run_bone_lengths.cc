#include "experiments/run_bone_lengths.h"

#include "core/status_macros.h"
#include "solvers/pose_solver.h"

namespace orpose {

std::string BoneLengthGroup(const FrameInfo& info) {
  return info.subject.empty() ? info.sequence : info.subject;
}

absl::StatusOr<std::map<std::string, BoneLengthEstimator::Estimate>> EstimateRunBoneLengths(
    const Skeleton& skeleton, const std::vector<CameraRig>& rigs,
    const std::vector<double>& template_mm, DatasetReader* reader,
    const std::vector<int64_t>& rows) {
  BoneLengthEstimator estimator(skeleton, BoneLengthEstimateOptions{});
  for (const int64_t row : rows) {
    ORPOSE_ASSIGN_OR_RETURN(const Frame frame, reader->ReadFrame(row));
    const FrameObservations observations = ExtractObservations(frame);
    ORPOSE_ASSIGN_OR_RETURN(
        const bool use_keypoints,
        UseKeypoints(ObservationSource::kAuto, frame, "bone_lengths: estimate"));
    estimator.AddFrame(BoneLengthGroup(frame.info), rigs[frame.info.rig].cameras,
                       use_keypoints ? observations.keypoint_peaks : observations.peaks);
  }
  return estimator.Estimates(template_mm);
}

}  // namespace orpose
