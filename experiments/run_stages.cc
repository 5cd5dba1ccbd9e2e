#include "experiments/run_stages.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/status_macros.h"

namespace orpose {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void RecordSummary(const SolveSummary& summary, StageLog* log) {
  ++log->solves;
  log->iterations += summary.iterations;
  if (std::isfinite(summary.initial_cost) && std::isfinite(summary.final_cost)) {
    log->initial_cost += summary.initial_cost;
    log->final_cost += summary.final_cost;
    ++log->costed;
  }
  if (!summary.termination.empty()) ++log->terminations[summary.termination];
}

void RecordFailure(const absl::Status& status, long frames, StageLog* log) {
  log->failed_frames += frames;
  if (log->first_failures.size() < 5) log->first_failures.emplace_back(status.message());
}

// One frame through the frame stages; `f` is its index in the run.
void SolveFrame(const ExperimentConfig& config, const RunContext& context, const Frame& frame,
                std::size_t f, StageOutputs* outputs) {
  const PoseEstimate* previous = nullptr;
  for (std::size_t s = 0; s < config.stages.size() && config.stages[s].frame_solver != nullptr;
       ++s) {
    const PoseProblem problem{context.skeleton, context.cameras, frame, context.bone_lengths_mm,
                              previous};
    const Clock::time_point start = Clock::now();
    absl::StatusOr<SolveResult> result = config.stages[s].frame_solver->Solve(problem);
    outputs->logs[s].time_ms += MillisecondsSince(start);
    if (result.ok()) {
      outputs->poses[s][f] = std::move(result->pose);
      outputs->has_pose[s][f] = true;
      RecordSummary(result->summary, &outputs->logs[s]);
    } else {
      RecordFailure(result.status(), 1, &outputs->logs[s]);
      if (previous != nullptr) {  // keep the previous stage's pose
        outputs->poses[s][f] = *previous;
        outputs->has_pose[s][f] = true;
      }
    }
    previous = outputs->has_pose[s][f] ? &outputs->poses[s][f] : nullptr;
  }
}

// One clip [begin, end) through sequence stage s.
void SolveClip(const ExperimentConfig& config, const RunContext& context,
               const std::vector<FrameObservations>& observations, std::size_t s,
               std::size_t begin, std::size_t end, StageOutputs* outputs) {
  StageLog& log = outputs->logs[s];
  const std::vector<bool>& seeded = outputs->has_pose[s - 1];
  const long frames = static_cast<long>(end - begin);
  if (std::find(seeded.begin() + begin, seeded.begin() + end, false) != seeded.begin() + end) {
    RecordFailure(absl::FailedPreconditionError(
                      absl::StrCat("sequence '", observations[begin].info.sequence,
                                   "': the previous stage failed on some of its frames")),
                  frames, &log);
    return;
  }
  const std::vector<FrameObservations> clip(observations.begin() + begin,
                                            observations.begin() + end);
  const std::vector<PoseEstimate> initial(outputs->poses[s - 1].begin() + begin,
                                          outputs->poses[s - 1].begin() + end);
  const SequenceProblem problem{context.skeleton, context.cameras, context.bone_lengths_mm, clip,
                                initial};
  const Clock::time_point start = Clock::now();
  absl::StatusOr<std::vector<SolveResult>> results =
      config.stages[s].sequence_solver->SolveSequence(problem);
  log.time_ms += MillisecondsSince(start);
  if (!results.ok() || results->size() != clip.size()) {
    RecordFailure(results.ok() ? absl::InternalError("wrong number of poses returned")
                               : results.status(),
                  frames, &log);
    return;
  }
  for (std::size_t f = begin; f < end; ++f) {
    outputs->poses[s][f] = std::move((*results)[f - begin].pose);
    outputs->has_pose[s][f] = true;
  }
  if (!results->empty()) RecordSummary(results->front().summary, &log);
}

}  // namespace

absl::StatusOr<StageOutputs> RunFrameStages(const ExperimentConfig& config,
                                            const RunContext& context, DatasetReader* reader,
                                            std::vector<int64_t> rows,
                                            std::vector<FrameObservations>* observations,
                                            std::ostream& progress) {
  const std::size_t num_stages = config.stages.size();
  const std::size_t num_frames = rows.size();
  StageOutputs outputs;
  outputs.rows = std::move(rows);
  outputs.infos.resize(num_frames);
  outputs.truths.resize(num_frames);
  outputs.poses.assign(num_stages, std::vector<PoseEstimate>(num_frames));
  outputs.has_pose.assign(num_stages, std::vector<bool>(num_frames, false));
  outputs.logs.resize(num_stages);
  PckhAccumulator pckh(context.skeleton);
  HeatmapFuser fuser(config.fusion);  // keeps its buffers and per-view geometry across frames
  const bool has_sequence_stage = config.stages.back().sequence_solver != nullptr;
  const Clock::time_point run_start = Clock::now();
  Clock::time_point last_progress = run_start;
  for (std::size_t f = 0; f < num_frames; ++f) {
    ORPOSE_ASSIGN_OR_RETURN(Frame frame, reader->ReadFrame(outputs.rows[f]));
    const Clock::time_point fusion_start = Clock::now();
    if (config.fusion.type != FusionOptions::Type::kNone) {
      ORPOSE_RETURN_IF_ERROR(fuser.Fuse(context.skeleton, context.cameras,
                                        context.bone_lengths_mm, frame.imu_directions,
                                        &frame.heatmaps));
    }
    outputs.fusion_ms += MillisecondsSince(fusion_start);
    if (frame.ground_truth.has_value()) {
      pckh.Add(frame.heatmaps, context.cameras, *frame.ground_truth);
    }
    outputs.truths[f] = frame.ground_truth;
    outputs.infos[f] = frame.info;
    if (has_sequence_stage) observations->push_back(ExtractObservations(frame));
    SolveFrame(config, context, frame, f, &outputs);
    if (MillisecondsSince(last_progress) > 2000.0) {
      last_progress = Clock::now();
      progress << absl::StrFormat("orpose run: frame %d/%d, %.1f s\n", f + 1, num_frames,
                                  MillisecondsSince(run_start) / 1000.0);
      progress.flush();
    }
  }
  for (std::size_t t = 0; t < kPckhThresholds.size(); ++t) outputs.pckh[t] = pckh.Table(t);
  return outputs;
}

void RunSequenceStages(const ExperimentConfig& config, const RunContext& context,
                       const std::vector<FrameObservations>& observations,
                       StageOutputs* outputs) {
  const std::size_t num_frames = outputs->rows.size();
  for (std::size_t s = 0; s < config.stages.size(); ++s) {
    if (config.stages[s].sequence_solver == nullptr) continue;
    std::size_t begin = 0;
    while (begin < num_frames) {
      std::size_t end = begin + 1;
      while (end < num_frames && observations[end].info.sequence == observations[begin].info.sequence) {
        ++end;
      }
      SolveClip(config, context, observations, s, begin, end, outputs);
      if (!outputs->has_pose[s][begin]) {  // the clip failed: keep the previous stage's poses
        for (std::size_t f = begin; f < end; ++f) {
          outputs->poses[s][f] = outputs->poses[s - 1][f];
          outputs->has_pose[s][f] = outputs->has_pose[s - 1][f];
        }
      }
      begin = end;
    }
  }
}

}  // namespace orpose
