#ifndef ORPOSE_CORE_SKELETON_H_
#define ORPOSE_CORE_SKELETON_H_

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"

namespace orpose {

// The joint groups of the paper's tables; kOther holds every joint not in the six.
enum class JointGroup { kHip, kKnee, kAnkle, kShoulder, kElbow, kWrist, kOther };

// A directed edge parent → child (a tree limb, or an IMU limb measured as child − parent).
struct Bone {
  int parent = -1;
  int child = -1;
};

// A kinematic tree. Joint 0 is the root (parents[0] == -1). `bones` holds one bone per
// non-root joint, ordered so that a bone's parent joint is reached before its child
// (breadth-first from the root). Each IMU limb is one of the bones.
struct Skeleton {
  std::string name;
  std::vector<std::string> joint_names;
  std::vector<int> parents;
  std::vector<JointGroup> groups;
  std::vector<Bone> bones;
  std::vector<Bone> imu_limbs;      // IMU limb b measures the direction of child − parent
  std::vector<int> imu_limb_bones;  // imu_limbs[b] == bones[imu_limb_bones[b]]

  int num_joints() const { return static_cast<int>(joint_names.size()); }
  int num_bones() const { return static_cast<int>(bones.size()); }
  int num_imu_limbs() const { return static_cast<int>(imu_limbs.size()); }
  // -1 when absent.
  int JointIndex(std::string_view joint_name) const;
  // For each joint, its children in bone order.
  std::vector<std::vector<int>> Children() const;
};

std::string_view JointGroupName(JointGroup group);  // "hip", ..., "other"
std::vector<std::string> JointGroupNames();              // every group's name, in enum order
std::optional<JointGroup> ParseJointGroup(std::string_view name);  // nullopt for an unknown name

// Length of every bone of `joints` (3 × J, mm), in bone order.
std::vector<double> BoneLengths(const Skeleton& skeleton, const Eigen::Matrix3Xd& joints);
// Mean bone lengths over poses (the limb-length template); error when `poses` is empty or a
// pose has the wrong number of joints.
absl::StatusOr<std::vector<double>> MeanBoneLengths(const Skeleton& skeleton,
                                                    const std::vector<Eigen::Matrix3Xd>& poses);
}  // namespace orpose

#endif  // ORPOSE_CORE_SKELETON_H_
