#ifndef ORPOSE_EXPERIMENTS_RUN_STAGES_H_
#define ORPOSE_EXPERIMENTS_RUN_STAGES_H_

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "core/frame.h"
#include "core/metrics.h"
#include "core/skeleton.h"
#include "experiments/experiment_config.h"
#include "io/dataset.h"
#include "solvers/pose_solver.h"

namespace orpose {

// Per stage: time, failures and the solvers' summaries, reduced to what a researcher compares.
struct StageLog {
  double time_ms = 0.0;  // summed over the run
  long failed_frames = 0;  // frames where the stage failed and the previous pose was kept
  long solves = 0;       // frames for a frame stage, clips for a sequence stage
  double iterations = 0.0;
  double initial_cost = 0.0, final_cost = 0.0;
  long costed = 0;
  std::map<std::string, long> terminations;
  std::vector<std::string> first_failures;  // a few messages, in frame order
};

// What the 2D stage and the pipeline produced for the selected frames.
struct StageOutputs {
  std::vector<int64_t> rows;                    // the dataset rows read, in order
  std::vector<FrameInfo> infos;                 // per frame
  std::vector<std::optional<Eigen::Matrix3Xd>> truths;
  std::vector<std::vector<PoseEstimate>> poses;  // [stage][frame]
  std::vector<std::vector<bool>> has_pose;       // [stage][frame]; false: no answer (NaN)
  std::vector<StageLog> logs;                    // per stage
  double fusion_ms = 0.0;                        // summed over the run
  std::array<GroupTable, 3> pckh{};              // of the heatmaps entering the solvers
};

// What every stage of a run shares.
struct RunContext {
  const Skeleton& skeleton;
  const std::vector<Camera>& cameras;
  const std::vector<double>& bone_lengths_mm;
};

// Reads the frames `rows` one by one, fuses their heatmaps (config.fusion) and runs the frame
// stages, each seeded by the one before; a stage that fails keeps the previous stage's pose.
// Sequence stages get their observations in `observations` (filled only when the pipeline
// has one). `progress` gets a line every few seconds.
absl::StatusOr<StageOutputs> RunFrameStages(const ExperimentConfig& config,
                                            const RunContext& context, DatasetReader* reader,
                                            std::vector<int64_t> rows,
                                            std::vector<FrameObservations>* observations,
                                            std::ostream& progress);

// Runs the sequence stages, each clip (consecutive frames of one sequence) in one problem,
// seeded by the stage before; a clip the stage cannot answer keeps the previous poses.
void RunSequenceStages(const ExperimentConfig& config, const RunContext& context,
                       const std::vector<FrameObservations>& observations, StageOutputs* outputs);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_RUN_STAGES_H_
