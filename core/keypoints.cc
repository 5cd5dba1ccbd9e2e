#include "core/keypoints.h"

#include <algorithm>

namespace orpose {

HeatmapStack RenderKeypointHeatmaps(const Keypoints& keypoints, const std::vector<Camera>& cameras,
                                    const KeypointRendering& rendering) {
  const int views = static_cast<int>(keypoints.size());
  const int joints = views > 0 ? static_cast<int>(keypoints[0].cols()) : 0;
  const int size = rendering.size;
  HeatmapStack heatmaps(views, joints, size, size);
  const double inverse_two_sigma_sq = 1.0 / (2.0 * rendering.sigma_px * rendering.sigma_px);
  for (int v = 0; v < views; ++v) {
    const Eigen::Matrix3Xd& view = keypoints[v];
    Eigen::Vector2d low(cameras[v].width - 1.0, cameras[v].height - 1.0), high(0.0, 0.0);
    bool any = false;
    for (int j = 0; j < joints; ++j) {
      if (!IsDetected(view.col(j))) continue;
      low = low.cwiseMin(view.col(j).head<2>());
      high = high.cwiseMax(view.col(j).head<2>());
      any = true;
    }
    if (!any) {
      low.setZero();
      high = Eigen::Vector2d(cameras[v].width - 1.0, cameras[v].height - 1.0);
    }
    const Eigen::Vector2d center = 0.5 * (low + high);
    const double side = std::max(rendering.min_side_px,
                                 any ? rendering.box_scale * (high - low).maxCoeff()
                                     : (high - low).maxCoeff());
    // heatmap = s (image − centre) + (size − 1) / 2 with s = size / side.
    const double scale = size / side;
    Affine2d affine = Affine2d::Zero();
    affine(0, 0) = affine(1, 1) = scale;
    affine.col(2) = Eigen::Vector2d::Constant(0.5 * (size - 1)) - scale * center;
    heatmaps.set_heatmap_from_image(v, affine);
    for (int j = 0; j < joints; ++j) {
      if (!IsDetected(view.col(j))) continue;
      const Eigen::Vector2d k = heatmaps.ImageToHeatmap(v, view.col(j).head<2>());
      float* map = heatmaps.map(v, j);
      for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
          const double d2 = (x - k.x()) * (x - k.x()) + (y - k.y()) * (y - k.y());
          map[y * size + x] = static_cast<float>(view(2, j) * std::exp(-d2 * inverse_two_sigma_sq));
        }
      }
    }
  }
  return heatmaps;
}

}  // namespace orpose
