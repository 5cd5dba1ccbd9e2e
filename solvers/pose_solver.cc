#include "solvers/pose_solver.h"

#include <limits>

#include "absl/strings/str_cat.h"

namespace orpose {

absl::StatusOr<ObservationSource> ParseObservationSource(const std::string& name) {
  if (name == "auto") return ObservationSource::kAuto;
  if (name == "keypoints") return ObservationSource::kKeypoints;
  if (name == "heatmap_peaks") return ObservationSource::kHeatmapPeaks;
  return absl::InvalidArgumentError(absl::StrCat(
      "observations: expected auto, keypoints or heatmap_peaks, found '", name, "'"));
}

absl::StatusOr<bool> UseKeypoints(ObservationSource source, bool has_keypoints,
                                  bool has_detector_heatmaps, const std::string& where) {
  switch (source) {
    case ObservationSource::kAuto:
      return has_keypoints && !has_detector_heatmaps;
    case ObservationSource::kKeypoints:
      if (!has_keypoints) {
        return absl::FailedPreconditionError(absl::StrCat(
            where, ": observations: keypoints, but the frame has no keypoints (the dataset has "
                   "no /frames/keypoints); use heatmap_peaks or auto"));
      }
      return true;
    case ObservationSource::kHeatmapPeaks:
      return false;
  }
  return false;
}

absl::StatusOr<bool> UseKeypoints(ObservationSource source, const Frame& frame,
                                  const std::string& where) {
  return UseKeypoints(source, !frame.keypoints.empty(),
                      !frame.heatmaps.empty() && !frame.heatmaps_from_keypoints, where);
}

std::vector<std::vector<HeatmapPeak>> KeypointPeaks(const Keypoints& keypoints) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::vector<HeatmapPeak>> peaks(keypoints.size());
  for (size_t view = 0; view < keypoints.size(); ++view) {
    for (int joint = 0; joint < keypoints[view].cols(); ++joint) {
      const Eigen::Vector3d keypoint = keypoints[view].col(joint);
      HeatmapPeak peak;
      peak.pixel_in_heatmap = Eigen::Vector2d(nan, nan);
      peak.pixel_in_image = keypoint.head<2>();
      peak.value = IsDetected(keypoint) ? keypoint.z() : 0.0;
      peaks[view].push_back(peak);
    }
  }
  return peaks;
}

FrameObservations ExtractObservations(const Frame& frame) {
  FrameObservations observations;
  observations.info = frame.info;
  observations.imu_directions = frame.imu_directions;
  observations.keypoint_peaks = KeypointPeaks(frame.keypoints);
  observations.heatmaps_from_keypoints = frame.heatmaps_from_keypoints;
  const HeatmapStack& heatmaps = frame.heatmaps;
  observations.peaks.resize(heatmaps.views());
  for (int view = 0; view < heatmaps.views(); ++view) {
    observations.peaks[view].reserve(heatmaps.joints());
    for (int joint = 0; joint < heatmaps.joints(); ++joint) {
      observations.peaks[view].push_back(FindPeak(heatmaps, view, joint));
    }
  }
  return observations;
}

}  // namespace orpose
