#ifndef ORPOSE_SIM_DETECTOR_H_
#define ORPOSE_SIM_DETECTOR_H_

#include <array>
#include <random>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/camera.h"
#include "core/heatmap.h"
#include "core/skeleton.h"
#include "io/config.h"
#include "yaml-cpp/yaml.h"

namespace orpose::sim {

inline constexpr int kNumGroups = 7;  // JointGroup order: hip, knee, ankle, shoulder, elbow,
                                      // wrist, other
inline constexpr std::array<const char*, kNumGroups> kGroupKeys = {
    "hip", "knee", "ankle", "shoulder", "elbow", "wrist", "other"};

// The crop of one view: a square in the image, mapped to crop_size² pixels and then to
// heatmap_size² heatmap pixels (box edges on pixel edges, so heatmap x = (u − left) · W / side
// − 0.5).
// - `joints` (default), as a 2D detector's box: the bounding box of the projected joints
//   (those in front of the camera), its larger side grown by `margin` of it on each side,
//   side = (1 + 2 margin) · max(width, height), centred on the box.
// - `root_box`, as the Total Capture toolbox: a box around the root in the camera frame
//   (±half_width_mm horizontally, below_mm under and above_mm over the root, at the root's
//   depth), projected; the square around the projected box's centre with the larger side.
// Then the jitter, if any, moves the centre and scales the side.
struct CropOptions {
  enum class Mode { kJoints, kRootBox };
  Mode mode = Mode::kJoints;      // `mode: joints | root_box`
  double margin = 0.15;           // joints: extra side on each side, fraction of the box's side
  double half_width_mm = 1000.0;  // root_box: horizontal half size of the box, mm
  double below_mm = 900.0;        // root_box: box extent below the root, mm
  double above_mm = 1100.0;       // root_box: box extent above the root, mm
  int crop_size = 256;            // side of the network input crop, px
  int heatmap_size = 64;          // side of the heatmaps, px
  double jitter_shift = 0.0;      // centre shift, uniform in ±jitter_shift · side (0: none)
  double jitter_scale = 0.0;      // side scaled by 1 + uniform in ±jitter_scale (0: none)
};

// heatmap_from_image of one view (see CropOptions) for the true joints (3 × J, mm, world;
// joint 0 is the root). When no square can be formed (root behind or at the camera in
// root_box mode; fewer than two joints in front of it, or all at one pixel, in joints mode)
// the whole image is fitted into the heatmap. Draws from `rng` only when there is jitter.
Affine2d CropAffine(const Camera& camera, const Eigen::Matrix3Xd& joints_in_world,
                    const CropOptions& options, std::mt19937_64* rng);

// The simulated 2D detector of one joint group. A joint's occlusion degree d in [0, 1]
// (0 visible, 1 fully occluded) interpolates each visible/occluded pair linearly.
// Besides the per-view noise, two 3D errors shared by all views move the point the detector
// sees (its projections are where the blobs go): a per-frame offset (shared_noise_mm) and a
// per-sequence offset fixed in the subject's heading frame (label_bias_mm: the detector's
// notion of the joint differs from the mocap's), both N(0, σ²) per axis. Triangulation cannot
// average these out over views.
struct GroupDetectorOptions {
  double noise_visible_px = 0.3;   // σ per axis of the blob centre when visible, heatmap px
  double noise_occluded_px = 1.5;  // σ per axis when fully occluded, heatmap px
  double peak_visible = 0.95;      // blob amplitude when visible
  double peak_occluded = 0.5;      // blob amplitude when fully occluded
  double wrong_visible = 0.0;      // probability that the peak lands on a wrong place, visible
  double wrong_occluded = 0.1;     // same when fully occluded
  double swap = 0.0;               // probability per view that a left/right pair swaps maps
  double shared_noise_mm = 0.0;    // σ per axis of the per-frame 3D offset, mm
  double label_bias_mm = 0.0;      // σ per axis of the per-sequence 3D offset, mm
};

// Self-occlusion: capsules along the skeleton's bones (radius by the group of the bone's
// child joint) and along the torso's sides (hip to shoulder on each side). For joint j in a
// view, each capsule not touching j and not containing j is tested against the segment from
// the camera centre to the point `margin_mm` before j; with d the smallest distance from that
// segment to the capsule's axis and r its radius, the degree is
// clamp((r − d) / (softness · r), 0, 1), the largest over capsules.
struct OcclusionOptions {
  bool enabled = true;
  std::array<double, kNumGroups> bone_radius_mm = {60, 75, 55, 60, 45, 38, 120};  // per group
  double torso_side_radius_mm = 70.0;  // the hip-to-shoulder capsules, mm (0: none)
  double softness = 0.5;               // fraction of r over which the degree rises to 1
  double margin_mm = 40.0;             // ray stops this far before the joint, mm
};

// Faint background blobs per map: a Poisson number with mean blobs_per_map, amplitudes
// uniform in [0, peak_max], centres uniform over the map.
struct ClutterOptions {
  double blobs_per_map = 1.0;
  double peak_max = 0.12;
  double sigma_px = 2.5;  // heatmap px
};

// The "SN" heatmap model: per view and joint a Gaussian blob (σ = blob_sigma_px) at the
// joint's projection plus noise; occluded joints get a weaker blob, larger noise and a chance
// of a wrong peak (the mirrored joint, or a point on a bone next to the joint, where a blob
// of the joint's normal amplitude goes while the true blob keeps wrong_true_fraction of it);
// left/right swaps; faint clutter. `ideal`: exact blobs only.
struct DetectorOptions {
  bool ideal = false;
  double blob_sigma_px = 2.0;          // heatmap px
  double truncate_sigmas = 4.0;        // blob values beyond this many σ are 0
  // The position noise n (σ per axis from the group) is bounded softly: |n| → L tanh(|n| / L),
  // so that noise alone stays under L heatmap px and gross errors come from wrong peaks.
  double noise_limit_px = 4.0;
  double wrong_mirror_fraction = 0.5;  // share of wrong peaks on the mirrored joint
  double wrong_true_fraction = 0.5;    // amplitude left at the true place on a wrong peak
  std::array<GroupDetectorOptions, kNumGroups> groups;
  OcclusionOptions occlusion;
  ClutterOptions clutter;
};

// The calibrated defaults (docs/simulator.md gives the calibration table).
DetectorOptions DefaultDetectorOptions();

// Reads `node` (every key optional; absent keys keep the values of `*options`).
absl::Status ParseDetectorOptions(const ConfigNode& node, DetectorOptions* options);
absl::Status ParseCropOptions(const ConfigNode& node, CropOptions* options);
YAML::Node DetectorOptionsToYaml(const DetectorOptions& options);
YAML::Node CropOptionsToYaml(const CropOptions& options);

// A capsule between two joints.
struct Capsule {
  int a = 0, b = 0;
  double radius_mm = 0.0;
};
// The capsules of OcclusionOptions for `skeleton`.
std::vector<Capsule> BuildCapsules(const Skeleton& skeleton, const OcclusionOptions& options);
// Occlusion degree in [0, 1] of `joint` seen from `camera_center` (see OcclusionOptions).
double OcclusionDegree(const Eigen::Matrix3Xd& joints, int joint,
                       const Eigen::Vector3d& camera_center, const std::vector<Capsule>& capsules,
                       const OcclusionOptions& options);

// Closest distance between segments [p0, p1] and [q0, q1].
double SegmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

// For each joint its left/right counterpart by name ("l…"/"r…", "left…"/"right…", either
// case), or -1.
std::vector<int> MirrorJoints(const Skeleton& skeleton);

// The subject's heading frame of a pose: columns left (hips' left − right, horizontal), forward,
// up (world Z); identity when the skeleton has no left/right hips or they are vertical.
Eigen::Matrix3d HeadingFrame(const Skeleton& skeleton, const Eigen::Matrix3Xd& joints);

// Renders one frame's heatmaps.
class DetectorModel {
 public:
  DetectorModel(const Skeleton& skeleton, const DetectorOptions& detector,
                const CropOptions& crop);

  struct Output {
    HeatmapStack heatmaps;
    Eigen::MatrixXd occlusion;  // views × joints, degree in [0, 1]
  };
  // The per-sequence label bias (3 × J, mm, heading frame) drawn from label_bias_mm.
  Eigen::Matrix3Xd DrawLabelBias(std::mt19937_64* rng) const;
  // The heatmap_from_image of every view for the true `joints` (CropAffine); Render's first
  // use of `rng`, so the same stream gives Render's crops.
  std::vector<Affine2d> Crops(const std::vector<Camera>& cameras, const Eigen::Matrix3Xd& joints,
                              std::mt19937_64* rng) const;
  // `joints`: 3 × J ground truth (mm, world); the crop is made from them (CropOptions).
  // `label_bias`: from DrawLabelBias, or empty for none.
  Output Render(const std::vector<Camera>& cameras, const Eigen::Matrix3Xd& joints,
                const Eigen::Matrix3Xd& label_bias, std::mt19937_64* rng) const;

 private:
  void AddBlob(const Eigen::Vector2d& center, double sigma, double amplitude, float* map) const;

  const Skeleton& skeleton_;
  const DetectorOptions detector_;
  const CropOptions crop_;
  std::vector<Capsule> capsules_;
  std::vector<int> mirror_;
  std::vector<std::vector<int>> nearby_bones_;  // per joint: bones touching it or a neighbour
};

}  // namespace orpose::sim

#endif  // ORPOSE_SIM_DETECTOR_H_
