#ifndef ORPOSE_SOLVERS_POSE_SOLVER_H_
#define ORPOSE_SOLVERS_POSE_SOLVER_H_

#include <limits>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/camera.h"
#include "core/frame.h"
#include "core/heatmap.h"
#include "core/skeleton.h"

namespace orpose {

// A 3D pose with a confidence per joint.
struct PoseEstimate {
  Eigen::Matrix3Xd joints;     // 3 × J, mm, world frame
  Eigen::VectorXd confidence;  // J, >= 0; a solver states its meaning
};

// What one solve reports besides the pose.
struct SolveSummary {
  double time_ms = 0.0;
  int iterations = 0;
  double initial_cost = std::numeric_limits<double>::quiet_NaN();
  double final_cost = std::numeric_limits<double>::quiet_NaN();
  std::string termination;  // e.g. "CONVERGENCE"; empty when not applicable
  // The limb lengths (mm, one per bone) the solve estimated for this frame's subject
  // (sequence_refine with limb_length.estimate); empty when it used the given lengths.
  std::vector<double> estimated_bone_lengths_mm;
};

struct SolveResult {
  PoseEstimate pose;
  SolveSummary summary;
};

// One frame's problem: data, priors and the previous stage's pose.
struct PoseProblem {
  const Skeleton& skeleton;
  const std::vector<Camera>& cameras;
  const Frame& frame;  // heatmaps after the 2D stage; ground truth only for reference protocols
  const std::vector<double>& bone_lengths_mm;  // template, one per skeleton bone
  const PoseEstimate* initial = nullptr;       // the previous stage's answer, if any
};

// A per-frame 3D solver. Solve() returns an error Status (never garbage) when the frame has
// no answer, e.g. a joint seen by fewer than two views or no pose meeting the constraints.
class PoseSolver {
 public:
  virtual ~PoseSolver() = default;
  virtual absl::StatusOr<SolveResult> Solve(const PoseProblem& problem) = 0;
};

// Which 2D evidence a stage reads (its `observations: auto | keypoints | heatmap_peaks`):
// the frame's keypoints, or the maxima of its heatmaps. `auto` (the default) means keypoints
// when the frame has keypoints and no detector heatmaps (none, or heatmaps rendered from the
// keypoints), heatmap peaks otherwise.
enum class ObservationSource { kAuto, kKeypoints, kHeatmapPeaks };
absl::StatusOr<ObservationSource> ParseObservationSource(const std::string& name);
inline constexpr const char* kObservationSourceNames[] = {"auto", "keypoints", "heatmap_peaks"};

// Whether `source` means the keypoints for a frame with (or without) keypoints and with (or
// without) detector heatmaps; FailedPrecondition naming `where` when keypoints are asked of
// a frame that has none.
absl::StatusOr<bool> UseKeypoints(ObservationSource source, bool has_keypoints,
                                  bool has_detector_heatmaps, const std::string& where);
absl::StatusOr<bool> UseKeypoints(ObservationSource source, const Frame& frame,
                                  const std::string& where);

// Keypoints as [view][joint] peaks: pixel_in_image = (u, v), value = the confidence, 0 for
// an undetected keypoint (pixel_in_heatmap is left NaN: there is no map).
std::vector<std::vector<HeatmapPeak>> KeypointPeaks(const Keypoints& keypoints);

// Compact per-frame evidence for solvers that take a whole clip at once.
struct FrameObservations {
  FrameInfo info;
  std::vector<std::vector<HeatmapPeak>> peaks;           // [view][joint] heatmap maxima
  std::vector<std::vector<HeatmapPeak>> keypoint_peaks;  // KeypointPeaks(); empty when none
  bool heatmaps_from_keypoints = false;  // the frame's heatmaps were rendered from keypoints
  ImuDirections imu_directions;          // 3 × B
};
FrameObservations ExtractObservations(const Frame& frame);

struct SequenceProblem {
  const Skeleton& skeleton;
  const std::vector<Camera>& cameras;
  const std::vector<double>& bone_lengths_mm;
  const std::vector<FrameObservations>& frames;  // one clip, in time order
  const std::vector<PoseEstimate>& initial;      // the previous stage's poses, one per frame
  // Frames per second of the clip, Hz (FrameInfo::frame_rate_hz); 0 = unknown.
  double frame_rate_hz = 0.0;
};

// A solver of a whole clip (e.g. with temporal terms); returns one result per frame.
class SequenceSolver {
 public:
  virtual ~SequenceSolver() = default;
  virtual absl::StatusOr<std::vector<SolveResult>> SolveSequence(const SequenceProblem& problem) = 0;
};

}  // namespace orpose

#endif  // ORPOSE_SOLVERS_POSE_SOLVER_H_
