#ifndef ORPOSE_CORE_FRAME_H_
#define ORPOSE_CORE_FRAME_H_

#include <cstdint>
#include <optional>
#include <string>

#include "Eigen/Core"
#include "core/heatmap.h"
#include "core/imu.h"
#include "core/keypoints.h"

namespace orpose {

// Where a frame comes from.
struct FrameInfo {
  std::string sequence;  // clip name; frames of one clip are consecutive in a dataset
  std::string subject;
  std::string action;
  int64_t frame_in_sequence = 0;
  // Index of the frame's camera rig in DatasetHeader::rigs (the same for a whole sequence).
  int rig = 0;
  // Frames per second of the frame's sequence, Hz; 0 when the dataset does not say.
  double frame_rate_hz = 0.0;
};

// Everything a solver sees of one frame (the cameras live in the dataset header, in the rig
// `info.rig`).
struct Frame {
  int64_t index = 0;  // row in the dataset
  FrameInfo info;
  HeatmapStack heatmaps;                         // V × J × H × W with the crop affines
  // V views of 3 × J (u, v, confidence) keypoints (core/keypoints.h); empty when the dataset
  // has none.
  Keypoints keypoints;
  // True when `heatmaps` were rendered from `keypoints` (a keypoint-only dataset) rather than
  // read from a detector.
  bool heatmaps_from_keypoints = false;
  ImuDirections imu_directions;                  // 3 × B, unit, NaN = missing
  std::optional<Eigen::Matrix3Xd> ground_truth;  // 3 × J, mm, world frame
};

}  // namespace orpose

#endif  // ORPOSE_CORE_FRAME_H_
