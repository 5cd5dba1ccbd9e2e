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

// Compact per-frame evidence for solvers that take a whole clip at once.
struct FrameObservations {
  FrameInfo info;
  std::vector<std::vector<HeatmapPeak>> peaks;  // [view][joint]
  ImuDirections imu_directions;                 // 3 × B
};
FrameObservations ExtractObservations(const Frame& frame);

struct SequenceProblem {
  const Skeleton& skeleton;
  const std::vector<Camera>& cameras;
  const std::vector<double>& bone_lengths_mm;
  const std::vector<FrameObservations>& frames;  // one clip, in time order
  const std::vector<PoseEstimate>& initial;      // the previous stage's poses, one per frame
};

// A solver of a whole clip (e.g. with temporal terms); returns one result per frame.
class SequenceSolver {
 public:
  virtual ~SequenceSolver() = default;
  virtual absl::StatusOr<std::vector<SolveResult>> SolveSequence(const SequenceProblem& problem) = 0;
};

}  // namespace orpose

#endif  // ORPOSE_SOLVERS_POSE_SOLVER_H_
