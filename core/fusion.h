#ifndef ORPOSE_CORE_FUSION_H_
#define ORPOSE_CORE_FUSION_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/camera.h"
#include "core/config.h"
#include "core/heatmap.h"
#include "core/imu.h"
#include "core/skeleton.h"

namespace orpose {

// The 2D stage that runs before the solvers. `none` leaves the heatmaps as they are; the
// ORN types are the paper's same-view (Eq. 2) and cross-view (Eq. 3) fusion.
struct FusionOptions {
  enum class Type { kNone, kOrnSameView, kOrnCrossView };
  Type type = Type::kNone;
  double lambda = 0.5;          // weight of the original heatmap, in [0, 1]
  int depth_samples = 200;      // K, depths sampled log-uniformly along each pixel's ray
  double depth_min_mm = 100.0;  // nearest sampled depth along the ray, mm
  double depth_max_mm = 10000.0;  // farthest sampled depth, mm (the room's maximum depth)

  // Reads the `fusion:` mapping strictly; `type` is required.
  static absl::StatusOr<FusionOptions> FromConfig(const ConfigNode& node);
  std::string TypeName() const;
};

// Fuses `heatmaps` in place with the IMU limb directions and the bone-length template.
absl::Status FuseHeatmaps(const FusionOptions& options, const Skeleton& skeleton,
                          const std::vector<Camera>& cameras,
                          const std::vector<double>& bone_lengths_mm,
                          const ImuDirections& imu_directions, HeatmapStack* heatmaps);

}  // namespace orpose

#endif  // ORPOSE_CORE_FUSION_H_
