#ifndef ORPOSE_SIM_RIG_H_
#define ORPOSE_SIM_RIG_H_

#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/camera.h"
#include "io/config.h"

namespace orpose::sim {

// A camera rig file (configs/rigs/*.yaml) holds either
//   ring:    {count, radius_mm, height_mm, look_at_mm, first_azimuth_deg | azimuths_deg,
//             heights_mm (optional, per camera), name_prefix, intrinsics...}
//   cameras: [{name, center_mm, look_at_mm | cam_from_world (9, row-major), intrinsics...}]
// where intrinsics are width, height, fx, fy, cx, cy and an optional
// distortion: {model: none|opencv|h36m, k1, k2, k3, p1, p2}; plus
//   default_cameras: [names]  (the cameras a simulation uses when it names none).
struct Rig {
  std::vector<Camera> cameras;
  std::vector<std::string> default_cameras;
};

absl::StatusOr<Rig> ParseRig(const ConfigNode& node);
absl::StatusOr<Rig> LoadRigFile(const std::string& path);

// cam_from_world of a camera at `center` looking at `target`, image x to the right and
// image y downwards with respect to world Z up. Fails when the view is vertical.
absl::StatusOr<Eigen::Matrix3d> LookAtRotation(const Eigen::Vector3d& center,
                                               const Eigen::Vector3d& target);

// The cameras of `rig` named in `names` (in that order); empty `names` = default_cameras,
// or all cameras when the rig has no defaults.
absl::StatusOr<std::vector<Camera>> SelectCameras(const Rig& rig,
                                                  const std::vector<std::string>& names);

}  // namespace orpose::sim

#endif  // ORPOSE_SIM_RIG_H_
