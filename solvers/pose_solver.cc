#include "solvers/pose_solver.h"

namespace orpose {

FrameObservations ExtractObservations(const Frame& frame) {
  FrameObservations observations;
  observations.info = frame.info;
  observations.imu_directions = frame.imu_directions;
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
