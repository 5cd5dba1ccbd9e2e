#include "sim/rig.h"

#include <cmath>

#include "Eigen/Geometry"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"

namespace orpose::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

absl::Status GetVector3(const ConfigNode& node, absl::string_view key, Eigen::Vector3d* value) {
  std::vector<double> numbers;
  ORPOSE_RETURN_IF_ERROR(node.GetRequired(key, &numbers));
  if (numbers.size() != 3) {
    return node.Error(key, absl::StrCat("expected 3 numbers (mm), found ", numbers.size()));
  }
  *value = Eigen::Vector3d(numbers[0], numbers[1], numbers[2]);
  return absl::OkStatus();
}

// width, height, fx, fy, cx, cy and the optional distortion mapping.
absl::Status ReadIntrinsics(const ConfigNode& node, Camera* camera) {
  ORPOSE_RETURN_IF_ERROR(node.GetRequired("width", &camera->width));
  ORPOSE_RETURN_IF_ERROR(node.GetRequired("height", &camera->height));
  ORPOSE_RETURN_IF_ERROR(node.GetRequired("fx", &camera->fx));
  ORPOSE_RETURN_IF_ERROR(node.GetRequired("fy", &camera->fy));
  ORPOSE_RETURN_IF_ERROR(node.GetRequired("cx", &camera->cx));
  ORPOSE_RETURN_IF_ERROR(node.GetRequired("cy", &camera->cy));
  if (camera->width <= 0 || camera->height <= 0) {
    return node.Error("width", "image size must be positive");
  }
  if (!(camera->fx > 0) || !(camera->fy > 0)) return node.Error("fx", "fx and fy must be > 0");
  if (node.Has("distortion")) {
    ORPOSE_ASSIGN_OR_RETURN(const ConfigNode distortion, node.Child("distortion"));
    std::string model;
    ORPOSE_RETURN_IF_ERROR(distortion.GetEnum("model", {"none", "opencv", "h36m"}, &model));
    ORPOSE_ASSIGN_OR_RETURN(camera->distortion, ParseDistortion(model));
    ORPOSE_RETURN_IF_ERROR(distortion.Get("k1", &camera->k1));
    ORPOSE_RETURN_IF_ERROR(distortion.Get("k2", &camera->k2));
    ORPOSE_RETURN_IF_ERROR(distortion.Get("k3", &camera->k3));
    ORPOSE_RETURN_IF_ERROR(distortion.Get("p1", &camera->p1));
    ORPOSE_RETURN_IF_ERROR(distortion.Get("p2", &camera->p2));
    ORPOSE_RETURN_IF_ERROR(distortion.CheckNoUnknownKeys());
  }
  return absl::OkStatus();
}

absl::Status CheckCamera(const ConfigNode& node, const Camera& camera) {
  const absl::Status status = camera.Validate();
  if (!status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(node.file(), ":", node.line(), ": ",
                                                   node.path(), ": camera '", camera.name,
                                                   "': ", status.message()));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Eigen::Matrix3d> LookAtRotation(const Eigen::Vector3d& center,
                                               const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = target - center;
  if (!(z.norm() > 1e-9)) return absl::InvalidArgumentError("look_at equals the camera centre");
  const Eigen::Vector3d z_axis = z.normalized();
  const Eigen::Vector3d x = z_axis.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) {
    return absl::InvalidArgumentError("the camera looks straight up or down; give cam_from_world");
  }
  const Eigen::Vector3d x_axis = x.normalized();
  const Eigen::Vector3d y_axis = z_axis.cross(x_axis);
  Eigen::Matrix3d cam_from_world;
  cam_from_world.row(0) = x_axis.transpose();
  cam_from_world.row(1) = y_axis.transpose();
  cam_from_world.row(2) = z_axis.transpose();
  return cam_from_world;
}

absl::StatusOr<Rig> ParseRig(const ConfigNode& node) {
  Rig rig;
  ORPOSE_RETURN_IF_ERROR(node.Get("default_cameras", &rig.default_cameras));
  if (node.Has("ring") == node.Has("cameras")) {
    return node.Error("ring", "a rig holds exactly one of 'ring' and 'cameras'");
  }
  if (node.Has("ring")) {
    ORPOSE_ASSIGN_OR_RETURN(const ConfigNode ring, node.Child("ring"));
    int count = 0;
    double radius = 0.0, height = 0.0, first_azimuth = 0.0;
    std::string prefix = "cam";
    Eigen::Vector3d look_at;
    std::vector<double> azimuths, heights;
    ORPOSE_RETURN_IF_ERROR(ring.GetInRange("count", 1, 64, &count));
    ORPOSE_RETURN_IF_ERROR(ring.GetRequired("radius_mm", &radius));
    ORPOSE_RETURN_IF_ERROR(ring.GetRequired("height_mm", &height));
    ORPOSE_RETURN_IF_ERROR(GetVector3(ring, "look_at_mm", &look_at));
    ORPOSE_RETURN_IF_ERROR(ring.Get("first_azimuth_deg", &first_azimuth));
    ORPOSE_RETURN_IF_ERROR(ring.Get("azimuths_deg", &azimuths));
    ORPOSE_RETURN_IF_ERROR(ring.Get("heights_mm", &heights));
    ORPOSE_RETURN_IF_ERROR(ring.Get("name_prefix", &prefix));
    if (!(radius > 0)) return ring.Error("radius_mm", "must be > 0");
    if (!azimuths.empty() && static_cast<int>(azimuths.size()) != count) {
      return ring.Error("azimuths_deg", absl::StrCat("expected ", count, " values, found ",
                                                     azimuths.size()));
    }
    if (!heights.empty() && static_cast<int>(heights.size()) != count) {
      return ring.Error("heights_mm",
                        absl::StrCat("expected ", count, " values, found ", heights.size()));
    }
    Camera intrinsics;
    ORPOSE_RETURN_IF_ERROR(ReadIntrinsics(ring, &intrinsics));
    ORPOSE_RETURN_IF_ERROR(ring.CheckNoUnknownKeys());
    for (int c = 0; c < count; ++c) {
      Camera camera = intrinsics;
      camera.name = absl::StrCat(prefix, c + 1);
      const double azimuth =
          (azimuths.empty() ? first_azimuth + 360.0 * c / count : azimuths[c]) * kPi / 180.0;
      const double z = heights.empty() ? height : heights[c];
      camera.center_in_world =
          Eigen::Vector3d(radius * std::cos(azimuth), radius * std::sin(azimuth), z);
      auto rotation = LookAtRotation(camera.center_in_world, look_at);
      if (!rotation.ok()) return ring.Error("look_at_mm", rotation.status().message());
      camera.cam_from_world = *rotation;
      ORPOSE_RETURN_IF_ERROR(CheckCamera(ring, camera));
      rig.cameras.push_back(camera);
    }
  } else {
    ORPOSE_ASSIGN_OR_RETURN(const std::vector<ConfigNode> list, node.ChildList("cameras"));
    for (const ConfigNode& entry : list) {
      Camera camera;
      ORPOSE_RETURN_IF_ERROR(entry.GetRequired("name", &camera.name));
      ORPOSE_RETURN_IF_ERROR(GetVector3(entry, "center_mm", &camera.center_in_world));
      if (entry.Has("look_at_mm") == entry.Has("cam_from_world")) {
        return entry.Error("look_at_mm", "give exactly one of look_at_mm and cam_from_world");
      }
      if (entry.Has("look_at_mm")) {
        Eigen::Vector3d look_at;
        ORPOSE_RETURN_IF_ERROR(GetVector3(entry, "look_at_mm", &look_at));
        auto rotation = LookAtRotation(camera.center_in_world, look_at);
        if (!rotation.ok()) return entry.Error("look_at_mm", rotation.status().message());
        camera.cam_from_world = *rotation;
      } else {
        std::vector<double> r;
        ORPOSE_RETURN_IF_ERROR(entry.Get("cam_from_world", &r));
        if (r.size() != 9) {
          return entry.Error("cam_from_world",
                             absl::StrCat("expected 9 numbers (row-major), found ", r.size()));
        }
        for (int k = 0; k < 9; ++k) camera.cam_from_world(k / 3, k % 3) = r[k];
      }
      ORPOSE_RETURN_IF_ERROR(ReadIntrinsics(entry, &camera));
      ORPOSE_RETURN_IF_ERROR(entry.CheckNoUnknownKeys());
      for (const Camera& other : rig.cameras) {
        if (other.name == camera.name) {
          return entry.Error("name", absl::StrCat("duplicate camera name '", camera.name, "'"));
        }
      }
      ORPOSE_RETURN_IF_ERROR(CheckCamera(entry, camera));
      rig.cameras.push_back(camera);
    }
    if (rig.cameras.empty()) return node.Error("cameras", "the list is empty");
  }
  ORPOSE_RETURN_IF_ERROR(node.CheckNoUnknownKeys());
  for (const std::string& name : rig.default_cameras) {
    bool found = false;
    for (const Camera& camera : rig.cameras) found = found || camera.name == name;
    if (!found) return node.Error("default_cameras", absl::StrCat("unknown camera '", name, "'"));
  }
  return rig;
}

absl::StatusOr<Rig> LoadRigFile(const std::string& path) {
  ORPOSE_ASSIGN_OR_RETURN(const ConfigNode node, ConfigNode::LoadFile(path));
  return ParseRig(node);
}

absl::StatusOr<std::vector<Camera>> SelectCameras(const Rig& rig,
                                                  const std::vector<std::string>& names) {
  const std::vector<std::string>& wanted = names.empty() ? rig.default_cameras : names;
  if (wanted.empty()) return rig.cameras;
  std::vector<Camera> cameras;
  std::vector<std::string> known;
  for (const Camera& camera : rig.cameras) known.push_back(camera.name);
  for (const std::string& name : wanted) {
    bool found = false;
    for (const Camera& camera : rig.cameras) {
      if (camera.name == name) {
        cameras.push_back(camera);
        found = true;
      }
    }
    if (!found) {
      return absl::InvalidArgumentError(absl::StrCat("unknown camera '", name, "'; the rig has: ",
                                                     absl::StrJoin(known, ", ")));
    }
  }
  return cameras;
}

}  // namespace orpose::sim
