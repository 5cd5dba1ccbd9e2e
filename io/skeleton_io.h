#ifndef ORPOSE_IO_SKELETON_IO_H_
#define ORPOSE_IO_SKELETON_IO_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/skeleton.h"

namespace orpose {

// Reads a skeleton file (configs/skeletons/<name>.yaml), strictly; errors name the file, key
// and line:
//   name: totalcapture16
//   joints:                              # in joint order; the first is the root (no parent)
//     - {name: root, group: other}
//     - {name: rhip, parent: root, group: hip}  # group: hip|knee|ankle|shoulder|elbow|wrist|other
//   imu_limbs:                           # optional; each must be a bone of the tree
//     - {parent: rhip, child: rkne}
// Parents may be listed after their children; the tree must be connected and acyclic.
absl::StatusOr<Skeleton> LoadSkeletonFile(const std::string& path);
// Loads configs/skeletons/<name>.yaml from the configuration directory (see ConfigDir());
// NotFound listing the known presets when there is no such file; the file's `name` must
// equal `name`.
absl::StatusOr<Skeleton> LoadSkeletonPreset(std::string_view name);

// Bone-length file: YAML `{skeleton: <name>, bone_lengths_mm: {<child joint>: <mm>, ...}}`,
// one entry per bone keyed by its child joint's name.
absl::StatusOr<std::vector<double>> LoadBoneLengthsFile(const Skeleton& skeleton,
                                                        const std::string& path);
absl::Status WriteBoneLengthsFile(const Skeleton& skeleton, const std::vector<double>& lengths,
                                  const std::string& path);

}  // namespace orpose

#endif  // ORPOSE_IO_SKELETON_IO_H_
