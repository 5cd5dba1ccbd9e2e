// libFuzzer target: the ground-truth readers — CSV, TRC and Total Capture's
// gt_skel_gbl_pos.txt (the table parser, then the joint map) — on the same bytes.

#include "core/skeleton.h"
#include "io/keypoint_import.h"
#include "io/skeleton_io.h"
#include "sim/motion.h"
#include "tests/fuzz/importer_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const orpose::Skeleton* skeleton =
      new orpose::Skeleton(*orpose::LoadSkeletonPreset("totalcapture16"));
  const std::string csv = orpose::fuzz::WriteInput("ground_truth", "gt.csv", data, size);
  (void)orpose::ReadGroundTruthCsv(csv, *skeleton);
  const std::string trc = orpose::fuzz::WriteInput("ground_truth", "gt.trc", data, size);
  (void)orpose::ReadGroundTruthTrc(trc, *skeleton);
  orpose::sim::SourceUnits inches;
  inches.scale_to_mm = 25.4;
  absl::StatusOr<orpose::sim::MotionClip> clip = orpose::sim::ParsePositionTable(
      std::string(reinterpret_cast<const char*>(data), size), "gt_skel_gbl_pos.txt", inches);
  if (clip.ok()) {
    (void)orpose::MapTotalCaptureJoints(clip->joint_names, clip->frames, *skeleton, "gt");
  }
  return 0;
}
