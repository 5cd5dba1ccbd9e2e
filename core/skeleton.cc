#include "core/skeleton.h"

#include <algorithm>
#include <array>
#include <optional>
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/status_macros.h"

namespace orpose {
namespace {

constexpr std::array<std::pair<std::string_view, JointGroup>, 7> kGroupNames = {{
    {"hip", JointGroup::kHip},
    {"knee", JointGroup::kKnee},
    {"ankle", JointGroup::kAnkle},
    {"shoulder", JointGroup::kShoulder},
    {"elbow", JointGroup::kElbow},
    {"wrist", JointGroup::kWrist},
    {"other", JointGroup::kOther},
}};

}  // namespace

std::vector<std::string> JointGroupNames() {
  std::vector<std::string> names;
  for (const auto& [name, group] : kGroupNames) names.emplace_back(name);
  return names;
}

std::optional<JointGroup> ParseJointGroup(std::string_view name) {
  for (const auto& [group_name, group] : kGroupNames) {
    if (group_name == name) return group;
  }
  return std::nullopt;
}

std::string_view JointGroupName(JointGroup group) {
  for (const auto& [name, g] : kGroupNames) {
    if (g == group) return name;
  }
  return "other";
}

int Skeleton::JointIndex(std::string_view joint_name) const {
  for (int j = 0; j < num_joints(); ++j) {
    if (joint_names[j] == joint_name) return j;
  }
  return -1;
}

std::vector<std::vector<int>> Skeleton::Children() const {
  std::vector<std::vector<int>> children(num_joints());
  for (const Bone& bone : bones) children[bone.parent].push_back(bone.child);
  return children;
}

std::vector<double> BoneLengths(const Skeleton& skeleton, const Eigen::Matrix3Xd& joints) {
  std::vector<double> lengths(skeleton.num_bones());
  for (int b = 0; b < skeleton.num_bones(); ++b) {
    const Bone& bone = skeleton.bones[b];
    lengths[b] = (joints.col(bone.child) - joints.col(bone.parent)).norm();
  }
  return lengths;
}

absl::StatusOr<std::vector<double>> MeanBoneLengths(const Skeleton& skeleton,
                                                    const std::vector<Eigen::Matrix3Xd>& poses) {
  if (poses.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "bone-length template of skeleton '", skeleton.name, "': expected at least one pose, found none"));
  }
  std::vector<double> sum(skeleton.num_bones(), 0.0);
  for (size_t f = 0; f < poses.size(); ++f) {
    if (poses[f].cols() != skeleton.num_joints()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "bone-length template of skeleton '%s': pose %d has %d joints, expected %d",
          skeleton.name, f, poses[f].cols(), skeleton.num_joints()));
    }
    if (!poses[f].allFinite()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "bone-length template of skeleton '%s': pose %d has NaN/Inf coordinates", skeleton.name, f));
    }
    const std::vector<double> lengths = BoneLengths(skeleton, poses[f]);
    for (int b = 0; b < skeleton.num_bones(); ++b) sum[b] += lengths[b];
  }
  for (double& s : sum) s /= static_cast<double>(poses.size());
  return sum;
}

}  // namespace orpose
