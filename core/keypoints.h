#ifndef ORPOSE_CORE_KEYPOINTS_H_
#define ORPOSE_CORE_KEYPOINTS_H_

#include <cmath>
#include <vector>

#include "Eigen/Core"
#include "core/camera.h"
#include "core/heatmap.h"

namespace orpose {

// 2D keypoints of V views × J joints: per view a 3 × J matrix whose column j is
// (u, v, confidence) with u, v distorted image pixels and confidence >= 0; u = v = NaN means
// "not detected" (its confidence is then ignored).
using Keypoints = std::vector<Eigen::Matrix3Xd>;

// A keypoint that can be used: finite u, v and a confidence > 0.
inline bool IsDetected(const Eigen::Vector3d& keypoint) {
  return std::isfinite(keypoint.x()) && std::isfinite(keypoint.y()) && keypoint.z() > 0.0;
}

// How keypoints become heatmaps for the stages that need maps (psm, orpsm, ORN, the heatmap
// term): per view a square crop around the box of its detected keypoints, enlarged by
// `box_scale` and at least `min_side_px` image pixels, mapped to `size` × `size` heatmap
// pixels (the box centre lands on the map centre (size − 1) / 2); per joint the map is
//   H(x, y) = c · exp(−‖(x, y) − k‖² / 2σ²)
// with k the keypoint in heatmap pixels, c its confidence and σ = `sigma_px` heatmap pixels.
// A view with no detected keypoint crops the whole image; an undetected joint's map is 0.
struct KeypointRendering {
  int size = 64;             // heatmap side, heatmap pixels; default 64 (the simulator's)
  double sigma_px = 2.0;     // Gaussian σ, heatmap pixels; default 2 (the simulator's blob)
  double box_scale = 1.25;   // crop side = box_scale × the keypoints' box side; default 1.25
  double min_side_px = 200;  // smallest crop side, image pixels; default 200
};

// Renders `keypoints` (V views, each 3 × J) for `cameras` (one per view, for the image size).
HeatmapStack RenderKeypointHeatmaps(const Keypoints& keypoints, const std::vector<Camera>& cameras,
                                    const KeypointRendering& rendering = {});

}  // namespace orpose

#endif  // ORPOSE_CORE_KEYPOINTS_H_
