#ifndef ORPOSE_EXPERIMENTS_RUN_STAGES_H_
#define ORPOSE_EXPERIMENTS_RUN_STAGES_H_

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "core/frame.h"
#include "core/metrics.h"
#include "core/skeleton.h"
#include "experiments/experiment_config.h"
#include "io/dataset.h"
#include "solvers/bone_length_estimate.h"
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
  // Per subject (FrameInfo::subject): the sums of the limb lengths the stage estimated
  // (SolveSummary::estimated_bone_lengths_mm, one per solve) and the number of solves.
  std::map<std::string, std::pair<std::vector<double>, long>> estimated_bone_lengths_mm;
};

// What the 2D stage and the pipeline produced for the selected frames.
struct StageOutputs {
  std::vector<int64_t> rows;                    // the dataset rows read, in order
  std::vector<FrameInfo> infos;                 // per frame
  std::vector<std::optional<Eigen::Matrix3Xd>> truths;
  std::vector<std::vector<PoseEstimate>> poses;  // [stage][frame]
  std::vector<std::vector<bool>> has_pose;       // [stage][frame]; false: no answer (NaN)
  std::vector<StageLog> logs;                    // per stage
  double fusion_ms = 0.0;                        // CPU, summed over the run
  double read_ms = 0.0;                          // CPU of reading the frames, summed
  PckhCounts pckh_counts;                        // of the heatmaps entering the solvers
  std::array<GroupTable, 3> pckh{};              // the same as tables
  int threads = 1;                               // worker threads
  double wall_time_s = 0.0;                      // the run, from the config read to the end
  // bone_lengths: estimate — the first pass's lengths per BoneLengthGroup; empty otherwise.
  std::map<std::string, BoneLengthEstimator::Estimate> estimated_bone_lengths;
};

// One frame's answers, handed over in frame order.
struct FrameOutput {
  int64_t row = 0;  // in the dataset
  FrameInfo info;
  std::optional<Eigen::Matrix3Xd> truth;
  std::vector<PoseEstimate> poses;  // [stage]
  std::vector<bool> has_pose;       // [stage]; false: no answer
};
// Takes the frames of a run one by one; an error ends the run.
using FrameSink = std::function<absl::Status(FrameOutput)>;

// What every stage of a run shares.
struct RunContext {
  const Skeleton& skeleton;
  const std::vector<CameraRig>& rigs;  // DatasetHeader::rigs: a frame's are rigs[info.rig]
  const std::vector<double>& bone_lengths_mm;
  // Frames per second of the sequences whose rate the dataset does not give (config
  // `frame_rate_hz`), Hz; 0: none.
  double frame_rate_hz = 0.0;
  // bone_lengths: estimate — lengths per BoneLengthGroup(); a frame of another group, or
  // every frame when null, takes bone_lengths_mm.
  const std::map<std::string, std::vector<double>>* group_bone_lengths_mm = nullptr;
};

// Reads the frames `rows` in order on the calling thread (the only one touching HDF5; the
// heatmaps are inflated and checked on the workers, DatasetReader::DecodeFrame),
// while config.threads workers, each with its own fuser and solvers built from
// config.stage_configs, fuse the heatmaps (config.fusion) and run the frame stages (each
// frame with its rig's cameras, context.rigs[info.rig]), each
// seeded by the one before; a stage that fails keeps the previous stage's pose. At most
// 2 frames per worker are queued and 4 per worker (+ 2) are between their read and their
// hand-over. Without sequence stages and with a `sink`, the frames go to `sink` in frame order
// (on the calling thread, as they finish) and StageOutputs' per-frame vectors stay empty; else
// they are kept there. Every result is the same for any thread count.
// Times are CPU times of the thread doing the work. Sequence stages get their observations
// in `observations` (filled only when the pipeline has one). `progress` gets a line every
// few seconds with frames done, frames/s and an ETA.
absl::StatusOr<StageOutputs> RunFrameStages(const ExperimentConfig& config,
                                            const RunContext& context, DatasetReader* reader,
                                            std::vector<int64_t> rows,
                                            std::vector<FrameObservations>* observations,
                                            const FrameSink& sink, std::ostream& progress);

// An error naming the sequence when the pipeline has a sequence stage and the frame's
// sequence has no frame rate (neither the dataset's nor context.frame_rate_hz).
absl::Status CheckFrameRate(const ExperimentConfig& config, const RunContext& context,
                            const FrameInfo& info);

// Runs the sequence stages, each clip (consecutive frames of one sequence) in one problem with
// its rig's cameras and its frame rate (the dataset's, else context.frame_rate_hz; a clip
// with neither is an error naming the sequence and the `frame_rate_hz` key),
// seeded by the stage before, clips in parallel on config.threads workers; a clip the stage
// cannot answer keeps the previous poses. With config.sequence_window = W > 0, a clip longer
// than W is solved in windows of W frames, each starting W - overlap after the one before
// (the last one ends at the clip's end); a frame takes its pose from the window in which it
// lies farthest from an edge, so the overlaps are split at their middle.
absl::Status RunSequenceStages(const ExperimentConfig& config, const RunContext& context,
                               const std::vector<FrameObservations>& observations,
                               StageOutputs* outputs, std::ostream& progress);

// The [begin, end) windows that cover a clip of `length` frames (one when window is 0 or
// not shorter than the clip), and for each the [keep_begin, keep_end) frames it answers.
struct SequenceWindow {
  std::size_t begin, end, keep_begin, keep_end;
};
std::vector<SequenceWindow> SequenceWindows(std::size_t length, int window, int overlap);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_RUN_STAGES_H_
