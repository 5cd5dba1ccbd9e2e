// `orpose info --data D`: a summary of a dataset file. Reads the header and each frame's
// labels, IMU directions and ground truth, never the heatmaps.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/skeleton.h"
#include "examples/commands.h"
#include "io/dataset.h"
#include "io/skeleton_io.h"

namespace orpose {
namespace {

// Counts in order of first appearance.
class Counter {
 public:
  void Add(const std::string& key) {
    const auto [it, inserted] = index_.emplace(key, keys_.size());
    if (inserted) {
      keys_.push_back(key);
      counts_.push_back(0);
    }
    ++counts_[it->second];
  }
  size_t size() const { return keys_.size(); }
  const std::string& key(size_t i) const { return keys_[i]; }
  int64_t count(size_t i) const { return counts_[i]; }

 private:
  std::map<std::string, size_t> index_;
  std::vector<std::string> keys_;
  std::vector<int64_t> counts_;
};

std::string CountList(const Counter& counter) {
  std::vector<std::string> parts;
  for (size_t i = 0; i < counter.size(); ++i) {
    parts.push_back(absl::StrFormat("%s (%d)", counter.key(i), counter.count(i)));
  }
  return absl::StrJoin(parts, ", ");
}

// One camera: size, intrinsics, centre and distortion.
void PrintCamera(const Camera& camera, std::ostream& out) {
  out << absl::StrFormat(
      "  %-10s %d×%d px  fx %.2f fy %.2f cx %.2f cy %.2f  centre (%.1f, %.1f, %.1f) mm\n",
      camera.name, camera.width, camera.height, camera.fx, camera.fy, camera.cx, camera.cy,
      camera.center_in_world.x(), camera.center_in_world.y(), camera.center_in_world.z());
  out << absl::StrFormat("  %-10s distortion %s", "",
                         std::string(DistortionName(camera.distortion)));
  if (camera.distortion != Distortion::kNone) {
    out << absl::StrFormat(": k1 %.6g k2 %.6g k3 %.6g p1 %.6g p2 %.6g", camera.k1, camera.k2,
                           camera.k3, camera.p1, camera.p2);
  }
  out << "\n";
}

// Prints the summary; the dataset's skeleton not matching its preset (or no such preset,
// with which `orpose run` refuses the file) is a FailedPrecondition returned after the whole
// summary is printed.
absl::Status PrintInfo(const std::string& path, std::ostream& out) {
  auto reader_or = DatasetReader::Open(path);
  if (!reader_or.ok()) return reader_or.status();
  DatasetReader& reader = **reader_or;
  const DatasetHeader& header = reader.header();
  const int64_t frames = reader.num_frames();
  const int views = header.num_views(), joints = header.joint_names.size();
  const int limbs = header.imu_limb_names.size();

  std::error_code error;
  const uintmax_t bytes = std::filesystem::file_size(path, error);
  out << "dataset: " << path;
  if (!error) out << absl::StrFormat(" (%.1f MB)", bytes / 1e6);
  out << "\n";

  out << "skeleton: " << header.skeleton_name << ", " << joints
      << " joints: " << absl::StrJoin(header.joint_names, " ") << "\n";
  absl::Status preset_status;
  const absl::StatusOr<Skeleton> preset = LoadSkeletonPreset(header.skeleton_name);
  if (!preset.ok()) {
    out << "  preset: not found (" << preset.status().message() << ")\n";
    preset_status = absl::FailedPreconditionError(
        absl::StrCat(path, ": /skeleton: no preset '", header.skeleton_name,
                     "': ", preset.status().message()));
  } else {
    const absl::Status match = CheckHeaderMatchesSkeleton(header, *preset, path);
    out << "  preset: "
        << (match.ok() ? "matches" : "DOES NOT MATCH: " + std::string(match.message())) << "\n";
    if (!match.ok()) {
      preset_status = absl::FailedPreconditionError(
          absl::StrCat("the dataset's skeleton does not match the preset '",
                       header.skeleton_name, "': ", match.message()));
    }
  }
  out << "IMU limbs: " << limbs;
  if (limbs > 0) out << ": " << absl::StrJoin(header.imu_limb_names, " ");
  out << "\n";
  out << "bone length template: ";
  if (header.bone_length_template_mm.has_value()) {
    std::vector<std::string> lengths;
    for (double length : *header.bone_length_template_mm) {
      lengths.push_back(absl::StrFormat("%.1f", length));
    }
    out << header.bone_length_template_mm->size() << " bones, mm: " << absl::StrJoin(lengths, " ")
        << "\n";
  } else {
    out << "none\n";
  }

  out << "cameras: " << views;
  if (header.rigs.size() > 1) out << " per rig, " << header.rigs.size() << " rigs";
  out << "\n";
  for (const CameraRig& rig : header.rigs) {
    if (header.rigs.size() > 1) out << "  rig " << rig.name << ":\n";
    for (const Camera& camera : rig.cameras) PrintCamera(camera, out);
  }
  const double map_mb = 4.0 * views * joints * header.heatmap_height * header.heatmap_width / 1e6;
  if (header.has_heatmaps) {
    out << absl::StrFormat(
        "heatmaps: %d×%d (H×W) per view and joint; %d×%d maps per frame (%.3g MB float32 "
        "uncompressed)\n",
        header.heatmap_height, header.heatmap_width, views, joints, map_mb);
  } else {
    out << absl::StrFormat(
        "heatmaps: none stored; rendered from the keypoints at %d×%d (H×W) per view and joint "
        "when a stage needs maps (%d×%d maps per frame, %.3g MB float32)\n",
        header.heatmap_height, header.heatmap_width, views, joints, map_mb);
  }
  out << "keypoints: " << (header.has_keypoints ? "yes (/frames/keypoints)" : "no") << "\n";
  out << "frames: " << frames << "\n";
  out << "ground truth: " << (header.has_ground_truth ? "yes" : "no") << "\n";

  // One pass over the frames' small fields (no heatmaps).
  Counter sequences, subjects, actions;
  std::map<std::string, std::string> sequence_labels;
  std::vector<int64_t> missing_per_limb(limbs, 0);
  int64_t missing = 0;
  for (int64_t f = 0; f < frames; ++f) {
    auto frame = reader.ReadFrameMetadata(f);
    if (!frame.ok()) return frame.status();
    sequences.Add(frame->info.sequence);
    subjects.Add(frame->info.subject);
    actions.Add(frame->info.action);
    std::string rate = frame->info.frame_rate_hz > 0.0
                           ? absl::StrFormat("%.6g Hz", frame->info.frame_rate_hz)
                           : std::string("rate unknown");
    if (header.rigs.size() > 1) {
      absl::StrAppend(&rate, ", rig ", header.rigs[frame->info.rig].name);
    }
    sequence_labels.emplace(frame->info.sequence,
                            absl::StrFormat("subject %s, action %s, %s", frame->info.subject,
                                            frame->info.action, rate));
    for (int b = 0; b < limbs; ++b) {
      if (std::isnan(frame->imu_directions(0, b))) {
        ++missing_per_limb[b];
        ++missing;
      }
    }
  }
  out << "sequences: " << sequences.size() << "\n";
  size_t name_width = 0;
  for (size_t i = 0; i < sequences.size(); ++i) {
    name_width = std::max(name_width, sequences.key(i).size());
  }
  for (size_t i = 0; i < sequences.size(); ++i) {
    out << absl::StrFormat("  %-*s %7d frames  (%s)\n", static_cast<int>(name_width),
                           sequences.key(i), sequences.count(i), sequence_labels[sequences.key(i)]);
  }
  out << "subjects: " << CountList(subjects) << "\n";
  out << "actions: " << CountList(actions) << "\n";
  if (limbs > 0 && frames > 0) {
    out << absl::StrFormat("IMU readings missing: %.2f%% (%d of %d)\n",
                           100.0 * missing / (frames * limbs), missing, frames * limbs);
    std::vector<std::string> per_limb;
    for (int b = 0; b < limbs; ++b) {
      per_limb.push_back(absl::StrFormat("%s %.2f%%", header.imu_limb_names[b],
                                         100.0 * missing_per_limb[b] / frames));
    }
    out << "  per limb: " << absl::StrJoin(per_limb, ", ") << "\n";
  } else {
    out << "IMU readings missing: n/a\n";
  }
  const int64_t config_lines =
      std::count(header.generator_config.begin(), header.generator_config.end(), '\n');
  out << "generator config: "
      << (header.generator_config.empty() ? std::string("none")
                                          : absl::StrFormat("%d line(s) of YAML", config_lines))
      << "\n";
  return preset_status;
}

}  // namespace

int RunInfoCommand(const CommandContext& context) {
  if (!context.overrides.empty()) {
    return ReportError("info", absl::InvalidArgumentError("--set is not used by 'info'"));
  }
  if (!context.positional.empty()) {
    return ReportError("info", absl::InvalidArgumentError(absl::StrFormat(
                                   "unexpected argument '%s'; usage: orpose info --data D",
                                   context.positional.front())));
  }
  if (FLAGS_data.empty()) {
    return ReportError(
        "info", absl::InvalidArgumentError("--data is required; usage: orpose info --data D"));
  }
  const absl::Status status = PrintInfo(FLAGS_data, std::cout);
  if (!status.ok()) return ReportError("info", status);
  return kExitOk;
}

}  // namespace orpose
