#ifndef ORPOSE_IO_KEYPOINT_IMPORT_H_
#define ORPOSE_IO_KEYPOINT_IMPORT_H_

#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/skeleton.h"

namespace orpose {

// 2D keypoint files of one camera, read into per-frame 3 × K matrices (u, v, confidence) in
// the format's own keypoint order, with "not detected" as u = v = NaN. docs/own_data.md
// gives the layouts and the joint maps.

// The keypoint layouts `orpose import --keypoint_format` accepts.
struct KeypointFormat {
  std::string name;                     // e.g. "openpose_body25"
  std::vector<std::string> keypoints;   // keypoint names in the format's order
  bool json = true;                     // OpenPose-style JSON folders; false: .npy files
};
// openpose_body25, openpose_coco18, coco17, halpe26 (JSON: OpenPose, or MMPose / RTMPose as
// Pose2Sim writes it), npy_<skeleton> (a .npy array [F, J, 3] in a skeleton's joint order).
absl::StatusOr<KeypointFormat> FindKeypointFormat(const std::string& name,
                                                  const Skeleton* skeleton);
inline constexpr char kKeypointFormatNames[] =
    "openpose_body25, openpose_coco18, coco17, halpe26, npy";

// A folder of OpenPose JSON files (one per frame, `*.json` in name order) of one camera:
// each file's `people[p].pose_keypoints_2d` is [u0, v0, c0, u1, ...] with `num_keypoints`
// triples; (0, 0, 0) or c = 0 is "not detected". With several people the one with the
// largest summed confidence is taken; a file without people is a frame with no detection.
absl::StatusOr<std::vector<Eigen::Matrix3Xd>> ReadOpenPoseFolder(const std::string& folder,
                                                                 int num_keypoints);

// A numpy .npy file holding float32 or float64 [F, K, 3] (C order): frames of (u, v, c);
// NaN (or c = 0 with u = v = 0) is "not detected". An .npz archive (np.savez, stored or
// compressed) is read too: its only array, or the one named `keypoints`.
absl::StatusOr<std::vector<Eigen::Matrix3Xd>> ReadKeypointsNpy(const std::string& path,
                                                               int num_keypoints);

// How each skeleton joint is made from a format's keypoints: the mean of the listed
// keypoints (all must be detected; the confidence is their minimum). A joint whose name is a
// keypoint's takes it; otherwise: root, midhip, hip ← midhip | hip | mean(lhip, rhip);
// neck ← neck | mean(lsho, rsho); belly ← mean(<root>, <neck>). NotFound naming the joint
// when a joint has no source.
absl::StatusOr<std::vector<std::vector<int>>> KeypointJointMap(const KeypointFormat& format,
                                                               const Skeleton& skeleton);
// Applies the map to one frame (3 × K → 3 × J).
Eigen::Matrix3Xd MapKeypoints(const Eigen::Matrix3Xd& keypoints,
                              const std::vector<std::vector<int>>& map);

// Ground truth: a CSV (or TSV) table with a header `frame,<joint>_x,<joint>_y,<joint>_z,...`
// naming the skeleton's joints (any order, every joint present), in mm; an empty cell (or
// NaN) makes that frame's ground truth missing. Returns one entry per frame number
// 0..max_frame (std::nullopt where absent or incomplete). Errors name the file and line.
absl::StatusOr<std::vector<std::optional<Eigen::Matrix3Xd>>> ReadGroundTruthCsv(
    const std::string& path, const Skeleton& skeleton);

// Ground truth from a TRC marker file (OpenSim / Pose2Sim, as WriteTrc writes it): markers
// named after the skeleton's joints (every joint present, others ignored), units from the
// header (mm, cm or m), Y up: (x, y, z)_trc → (x, −z, y) in orpose's Z-up frame. Frame# f
// (from 1) is frame f − 1; a marker with an empty cell makes that frame missing.
absl::StatusOr<std::vector<std::optional<Eigen::Matrix3Xd>>> ReadGroundTruthTrc(
    const std::string& path, const Skeleton& skeleton);

// Detector heatmaps of a capture, [F, V, J, H, W] (J in the skeleton's joint order), and per
// frame and view the crop box (x0, y0, x1, y1) in image pixels that the maps cover.
struct ImportedHeatmaps {
  int frames = 0, views = 0, joints = 0, height = 0, width = 0;
  std::vector<float> values;         // [F][V][J][H][W]
  std::vector<Eigen::Vector4d> crops;  // F × V boxes, frame-major; empty until read
  const float* frame(int f) const {
    return values.data() + static_cast<size_t>(f) * views * joints * height * width;
  }
};

// The maps from a .npy (the array), an .npz (array `heatmaps`; `crops` [F, V, 4] too when
// present) or an HDF5 file (datasets /heatmaps and optional /crops, any float type).
// InvalidArgument naming the file when the shape is not [F, `views`, `joints`, H, W].
absl::StatusOr<ImportedHeatmaps> ReadHeatmapArray(const std::string& path, int views,
                                                  int joints);

// The crop boxes of `heatmaps` from `spec`: "x0,y0,x1,y1" (one box for every frame and view)
// or a .npy/.npz file of [F, V, 4] or [V, 4] (one box per view for every frame). Boxes must
// have x1 > x0, y1 > y0 and finite values. Errors name the spec and the frame and view.
absl::Status ReadCropBoxes(const std::string& spec, ImportedHeatmaps* heatmaps);

// The heatmap_from_image affine of a crop box: the box's edges map to the outer edges of the
// map's pixels (pixel centres at integers), x_heatmap = (u − x0) · W / (x1 − x0) − 0.5.
Eigen::Matrix<double, 2, 3> HeatmapFromCropBox(const Eigen::Vector4d& box, int height, int width);

// Ground truth from Total Capture's joint names (gt_skel_gbl_pos.txt: Hips, Spine, Spine1,
// Spine2, Spine3, Neck, Head, RightShoulder, RightArm, RightForeArm, RightHand, LeftShoulder,
// ..., RightUpLeg, RightLeg, RightFoot, LeftUpLeg, LeftLeg, LeftFoot): `frames` are 3 × N in
// `names`' order (mm, as parsed by sim::ParsePositionTable). Each skeleton joint takes the
// Total Capture joint of its own name, else by the map of docs/own_data.md (root = Hips,
// rhip = RightUpLeg, ..., belly = Spine2, neck = Neck, nose = Head). NotFound naming a joint
// without a source; a frame with a non-finite value is missing.
absl::StatusOr<std::vector<std::optional<Eigen::Matrix3Xd>>> MapTotalCaptureJoints(
    const std::vector<std::string>& names, const std::vector<Eigen::Matrix3Xd>& frames,
    const Skeleton& skeleton, const std::string& where);

}  // namespace orpose

#endif  // ORPOSE_IO_KEYPOINT_IMPORT_H_
