#include "experiments/run_stages.h"

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/status_macros.h"
#include "experiments/run_bone_lengths.h"
#include "fusion/fusion.h"

namespace orpose {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// CPU time of the calling thread (ms): a per-frame cost that other threads do not inflate.
double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) * 1e3 + static_cast<double>(now.tv_nsec) * 1e-6;
}

// The limb lengths of a frame: its group's estimate under `bone_lengths: estimate`.
const std::vector<double>& BoneLengthsOf(const RunContext& context, const FrameInfo& info) {
  if (context.group_bone_lengths_mm == nullptr) return context.bone_lengths_mm;
  const auto found = context.group_bone_lengths_mm->find(BoneLengthGroup(info));
  return found == context.group_bone_lengths_mm->end() ? context.bone_lengths_mm : found->second;
}

// What one solve leaves for its stage's log; logs are reduced in frame order afterwards.
struct SolveRecord {
  bool ok = false;
  SolveSummary summary;
  std::string failure;
  double cpu_ms = 0.0;
};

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

void RecordFailure(const std::string& message, long frames, StageLog* log) {
  log->failed_frames += frames;
  if (log->first_failures.size() < 5) log->first_failures.push_back(message);
}

// "frames 120/2000, 35.2 frames/s, ETA 54 s" every few seconds.
class ProgressLine {
 public:
  ProgressLine(std::ostream& out, std::string what, std::size_t total)
      : out_(out), what_(std::move(what)), total_(total) {}
  void Update(std::size_t done) {
    if (SecondsSince(last_) < 2.0 || done == 0) return;
    last_ = Clock::now();
    const double rate = static_cast<double>(done) / SecondsSince(start_);
    out_ << absl::StrFormat("orpose run: %s %d/%d, %.1f/s, ETA %.0f s\n", what_, done, total_,
                            rate, static_cast<double>(total_ - done) / rate);
    out_.flush();
  }

 private:
  std::ostream& out_;
  const std::string what_;
  const std::size_t total_;
  const Clock::time_point start_ = Clock::now();
  Clock::time_point last_ = Clock::now();
};

// Waits for `threads` while printing progress of `done` out of `total`.
void JoinWithProgress(std::vector<std::thread>* threads, const std::atomic<std::size_t>& done,
                      std::size_t total, ProgressLine* line) {
  while (done.load() < total) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    line->Update(done.load());
  }
  for (std::thread& thread : *threads) thread.join();
}

// A bounded first-in first-out queue of frames from the reader to the workers.
class FrameQueue {
 public:
  explicit FrameQueue(std::size_t capacity) : capacity_(capacity) {}
  void Push(std::size_t index, FetchedFrame frame) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return items_.size() < capacity_; });
    items_.emplace_back(index, std::move(frame));
    not_empty_.notify_one();
  }
  // False once the queue is closed and empty.
  bool Pop(std::size_t* index, FetchedFrame* frame) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return !items_.empty() || closed_; });
    if (items_.empty()) return false;
    *index = items_.front().first;
    *frame = std::move(items_.front().second);
    items_.pop_front();
    not_full_.notify_one();
    return true;
  }
  void Close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
  }

 private:
  const std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable not_full_, not_empty_;
  std::deque<std::pair<std::size_t, FetchedFrame>> items_;
  bool closed_ = false;
};

// One worker's own fuser and frame solvers (null for sequence stages).
struct FrameWorker {
  HeatmapFuser fuser;
  std::vector<std::unique_ptr<PoseSolver>> solvers;
  PckhCounts pckh;
};

absl::StatusOr<FrameWorker> MakeFrameWorker(const ExperimentConfig& config) {
  FrameWorker worker{HeatmapFuser(config.fusion), {}, {}};
  for (std::size_t s = 0; s < config.stages.size(); ++s) {
    if (config.stages[s].frame_solver == nullptr) break;
    ORPOSE_ASSIGN_OR_RETURN(SolverStage stage, CreateSolverStage(config.stage_configs[s]));
    worker.solvers.push_back(std::move(stage.frame_solver));
  }
  return worker;
}

struct FrameResult {
  absl::Status decode_status;  // of the heatmaps, decoded on the worker
  double decode_ms = 0.0;
  absl::Status fusion_status;
  double fusion_ms = 0.0;
  std::vector<SolveRecord> records;  // per frame stage
  std::vector<char> answered;        // per frame stage
  std::vector<PoseEstimate> poses;   // per frame stage
};

// A frame between its read and its hand-over in frame order.
struct FrameSlot {
  FrameResult result;
  FrameInfo info;
  std::optional<Eigen::Matrix3Xd> truth;
  bool ready = false;  // the worker is done with it
};

// One frame through the 2D stage and the frame stages.
void ProcessFrame(const ExperimentConfig& config, const RunContext& context, Frame* frame,
                  FrameWorker* worker, FrameResult* result, FrameObservations* observations) {
  const std::vector<Camera>& cameras = context.rigs[frame->info.rig].cameras;
  const double fusion_start = ThreadCpuMs();
  const std::vector<double>& bone_lengths_mm = BoneLengthsOf(context, frame->info);
  if (config.fusion.type != FusionOptions::Type::kNone) {
    result->fusion_status =
        worker->fuser.Fuse(context.skeleton, cameras, bone_lengths_mm,
                           frame->imu_directions, &frame->heatmaps);
    if (!result->fusion_status.ok()) return;
  }
  result->fusion_ms = ThreadCpuMs() - fusion_start;
  if (frame->ground_truth.has_value()) {
    worker->pckh.Add(CountPckh(frame->heatmaps, cameras, *frame->ground_truth));
  }
  if (observations != nullptr) *observations = ExtractObservations(*frame);
  const std::size_t num_stages = worker->solvers.size();
  result->records.resize(num_stages);
  result->answered.assign(num_stages, 0);
  result->poses.resize(num_stages);
  const PoseEstimate* previous = nullptr;
  for (std::size_t s = 0; s < num_stages; ++s) {
    const PoseProblem problem{context.skeleton, cameras, *frame, bone_lengths_mm,
                              previous};
    SolveRecord& record = result->records[s];
    const double start = ThreadCpuMs();
    absl::StatusOr<SolveResult> solved = worker->solvers[s]->Solve(problem);
    record.cpu_ms = ThreadCpuMs() - start;
    record.ok = solved.ok();
    if (solved.ok()) {
      result->poses[s] = std::move(solved->pose);
      record.summary = std::move(solved->summary);
      result->answered[s] = 1;
    } else {
      record.failure = std::string(solved.status().message());
      if (previous != nullptr) {  // keep the previous stage's pose
        result->poses[s] = *previous;
        result->answered[s] = 1;
      }
    }
    previous = result->answered[s] ? &result->poses[s] : nullptr;
  }
}

// One window [begin, end) of a clip through sequence stage s.
struct WindowResult {
  SolveRecord record;
  std::vector<PoseEstimate> poses;
};

// A clip's frame rate: the dataset's, else the config's `frame_rate_hz` (0: neither).
double ClipFrameRateHz(const RunContext& context, const FrameInfo& info) {
  return info.frame_rate_hz > 0.0 ? info.frame_rate_hz : context.frame_rate_hz;
}

void SolveWindow(const RunContext& context, const std::vector<FrameObservations>& observations,
                 const StageOutputs& outputs, std::size_t s, std::size_t begin, std::size_t end,
                 SequenceSolver* solver, WindowResult* result) {
  const std::vector<FrameObservations> clip(observations.begin() + begin,
                                            observations.begin() + end);
  const std::vector<PoseEstimate> initial(outputs.poses[s - 1].begin() + begin,
                                          outputs.poses[s - 1].begin() + end);
  const FrameInfo& info = clip.front().info;
  const SequenceProblem problem{context.skeleton, context.rigs[info.rig].cameras,
                                BoneLengthsOf(context, info), clip, initial,
                                ClipFrameRateHz(context, info)};
  const double start = ThreadCpuMs();
  absl::StatusOr<std::vector<SolveResult>> results = solver->SolveSequence(problem);
  result->record.cpu_ms = ThreadCpuMs() - start;
  if (!results.ok() || results->size() != clip.size()) {
    result->record.failure =
        results.ok() ? "wrong number of poses returned" : std::string(results.status().message());
    return;
  }
  result->record.ok = true;
  if (!results->empty()) result->record.summary = results->front().summary;
  for (SolveResult& solved : *results) result->poses.push_back(std::move(solved.pose));
}

// The clips of the run: [begin, end) of consecutive frames of one sequence.
std::vector<std::pair<std::size_t, std::size_t>> Clips(
    const std::vector<FrameObservations>& observations) {
  std::vector<std::pair<std::size_t, std::size_t>> clips;
  for (std::size_t begin = 0, end = 0; begin < observations.size(); begin = end) {
    end = begin + 1;
    while (end < observations.size() &&
           observations[end].info.sequence == observations[begin].info.sequence) {
      ++end;
    }
    clips.emplace_back(begin, end);
  }
  return clips;
}

// Sequence stage s over every clip, the windows shared out among `threads` workers.
absl::Status RunSequenceStage(const ExperimentConfig& config, const RunContext& context,
                              const std::vector<FrameObservations>& observations, std::size_t s,
                              StageOutputs* outputs, std::ostream& progress) {
  StageLog& log = outputs->logs[s];
  const std::vector<bool>& seeded = outputs->has_pose[s - 1];
  struct Task {
    std::size_t clip;
    SequenceWindow window;  // frames relative to the clip's start
  };
  const std::vector<std::pair<std::size_t, std::size_t>> clips = Clips(observations);
  std::vector<Task> tasks;
  std::vector<bool> clip_seeded(clips.size());
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const auto [begin, end] = clips[c];
    clip_seeded[c] =
        std::find(seeded.begin() + begin, seeded.begin() + end, false) == seeded.begin() + end;
    if (!clip_seeded[c]) continue;
    for (const SequenceWindow& window :
         SequenceWindows(end - begin, config.sequence_window, config.sequence_overlap)) {
      tasks.push_back({c, window});
    }
  }
  const int threads = std::max(1, std::min<int>(config.threads, tasks.size()));
  std::vector<std::unique_ptr<SequenceSolver>> solvers;
  for (int t = 0; t < threads; ++t) {
    ORPOSE_ASSIGN_OR_RETURN(SolverStage stage, CreateSolverStage(config.stage_configs[s]));
    solvers.push_back(std::move(stage.sequence_solver));
  }
  std::vector<WindowResult> results(tasks.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, solver = solvers[t].get()] {
      for (std::size_t i = next++; i < tasks.size(); i = next++) {
        const std::size_t offset = clips[tasks[i].clip].first;
        SolveWindow(context, observations, *outputs, s, offset + tasks[i].window.begin,
                    offset + tasks[i].window.end, solver, &results[i]);
        ++done;
      }
    });
  }
  ProgressLine line(progress, absl::StrCat(config.stages[s].type, " windows"), tasks.size());
  JoinWithProgress(&pool, done, tasks.size(), &line);

  // In clip order: a clip with a failed window keeps the previous stage's poses.
  std::size_t i = 0;
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const auto [begin, end] = clips[c];
    const long frames = static_cast<long>(end - begin);
    if (!clip_seeded[c]) {
      RecordFailure(absl::StrCat("sequence '", observations[begin].info.sequence,
                                 "': the previous stage failed on some of its frames"),
                    frames, &log);
    }
    std::size_t first = i;
    bool ok = clip_seeded[c];
    for (; i < tasks.size() && tasks[i].clip == c; ++i) {
      log.time_ms += results[i].record.cpu_ms;
      ok = ok && results[i].record.ok;
    }
    if (clip_seeded[c] && !ok) {
      for (std::size_t k = first; k < i; ++k) {
        if (!results[k].record.ok) {
          RecordFailure(results[k].record.failure, frames, &log);
          break;
        }
      }
    }
    for (std::size_t k = first; ok && k < i; ++k) {
      RecordSummary(results[k].record.summary, &log);
      const std::vector<double>& estimated = results[k].record.summary.estimated_bone_lengths_mm;
      if (!estimated.empty()) {
        auto& [sums, solves] = log.estimated_bone_lengths_mm[observations[begin].info.subject];
        sums.resize(estimated.size(), 0.0);
        for (std::size_t b = 0; b < estimated.size(); ++b) sums[b] += estimated[b];
        ++solves;
      }
      const SequenceWindow& window = tasks[k].window;
      for (std::size_t f = window.keep_begin; f < window.keep_end; ++f) {
        outputs->poses[s][begin + f] = std::move(results[k].poses[f - window.begin]);
        outputs->has_pose[s][begin + f] = true;
      }
    }
    if (!ok) {
      for (std::size_t f = begin; f < end; ++f) {
        outputs->poses[s][f] = outputs->poses[s - 1][f];
        outputs->has_pose[s][f] = outputs->has_pose[s - 1][f];
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<SequenceWindow> SequenceWindows(std::size_t length, int window, int overlap) {
  const std::size_t w = static_cast<std::size_t>(std::max(window, 0));
  if (w == 0 || length <= w) return {{0, length, 0, length}};
  const std::size_t step = w - static_cast<std::size_t>(overlap);
  std::vector<SequenceWindow> windows;
  for (std::size_t begin = 0;; begin += step) {
    begin = std::min(begin, length - w);
    windows.push_back({begin, begin + w, begin, begin + w});
    if (begin + w == length) break;
  }
  for (std::size_t k = 1; k < windows.size(); ++k) {
    const std::size_t middle = (windows[k].begin + windows[k - 1].end) / 2;
    windows[k - 1].keep_end = middle;
    windows[k].keep_begin = middle;
  }
  return windows;
}

absl::StatusOr<StageOutputs> RunFrameStages(const ExperimentConfig& config,
                                            const RunContext& context, DatasetReader* reader,
                                            std::vector<int64_t> rows,
                                            std::vector<FrameObservations>* observations,
                                            const FrameSink& sink, std::ostream& progress) {
  const std::size_t num_stages = config.stages.size();
  const std::size_t num_frames = rows.size();
  StageOutputs outputs;
  outputs.rows = std::move(rows);
  outputs.logs.resize(num_stages);
  outputs.threads = std::max(1, config.threads);
  const bool has_sequence_stage = config.stages.back().sequence_solver != nullptr;
  const bool keep = has_sequence_stage || sink == nullptr;  // the frames stay in `outputs`
  if (keep) {
    outputs.infos.resize(num_frames);
    outputs.truths.resize(num_frames);
    outputs.poses.assign(num_stages, std::vector<PoseEstimate>(num_frames));
    outputs.has_pose.assign(num_stages, std::vector<bool>(num_frames, false));
  }
  if (has_sequence_stage) observations->assign(num_frames, FrameObservations{});

  std::vector<FrameWorker> workers;
  for (int t = 0; t < outputs.threads; ++t) {
    ORPOSE_ASSIGN_OR_RETURN(FrameWorker worker, MakeFrameWorker(config));
    workers.push_back(std::move(worker));
  }
  // Frame f lives in slot f % window from its read until it is handed over in frame order;
  // the reader waits for a free slot, so memory is bounded by the window, not the dataset.
  FrameQueue queue(2 * workers.size());
  const std::size_t window = 4 * workers.size() + 2;
  std::vector<FrameSlot> slots(window);
  std::mutex slots_mutex;
  std::condition_variable slot_ready;
  std::vector<std::thread> pool;
  for (FrameWorker& worker : workers) {
    pool.emplace_back([&, worker = &worker] {
      std::size_t f = 0;
      FetchedFrame fetched;
      while (queue.Pop(&f, &fetched)) {
        FrameSlot& slot = slots[f % window];
        const double start = ThreadCpuMs();
        slot.result.decode_status = reader->DecodeFrame(&fetched);
        slot.result.decode_ms = ThreadCpuMs() - start;
        if (slot.result.decode_status.ok()) {
          ProcessFrame(config, context, &fetched.frame, worker, &slot.result,
                       has_sequence_stage ? &(*observations)[f] : nullptr);
        }
        std::lock_guard<std::mutex> lock(slots_mutex);
        slot.ready = true;
        slot_ready.notify_all();
      }
    });
  }
  // Hands frame `handed` over (logs reduced in frame order, whatever the threads did).
  std::size_t handed = 0;
  auto hand_over = [&]() -> absl::Status {
    FrameSlot& slot = slots[handed % window];
    {
      std::unique_lock<std::mutex> lock(slots_mutex);
      slot_ready.wait(lock, [&] { return slot.ready; });
    }
    FrameResult& result = slot.result;
    ORPOSE_RETURN_IF_ERROR(result.decode_status);
    ORPOSE_RETURN_IF_ERROR(result.fusion_status);
    outputs.read_ms += result.decode_ms;
    outputs.fusion_ms += result.fusion_ms;
    FrameOutput frame{outputs.rows[handed], std::move(slot.info), std::move(slot.truth),
                      std::move(result.poses), std::vector<bool>(num_stages, false)};
    frame.poses.resize(num_stages);
    for (std::size_t s = 0; s < result.records.size(); ++s) {
      const SolveRecord& record = result.records[s];
      outputs.logs[s].time_ms += record.cpu_ms;
      if (record.ok) {
        RecordSummary(record.summary, &outputs.logs[s]);
      } else {
        RecordFailure(record.failure, 1, &outputs.logs[s]);
      }
      frame.has_pose[s] = result.answered[s] != 0;
    }
    slot = FrameSlot();
    if (keep) {
      outputs.infos[handed] = std::move(frame.info);
      outputs.truths[handed] = std::move(frame.truth);
      for (std::size_t s = 0; s < num_stages; ++s) {
        outputs.poses[s][handed] = std::move(frame.poses[s]);
        outputs.has_pose[s][handed] = frame.has_pose[s];
      }
    } else {
      ORPOSE_RETURN_IF_ERROR(sink(std::move(frame)));
    }
    ++handed;
    return absl::OkStatus();
  };
  // The reader runs ahead of the workers by the queue's capacity; HDF5 stays on this thread,
  // the workers inflate the heatmaps (FetchFrame here, DecodeFrame there).
  ProgressLine line(progress, "frames", num_frames);
  absl::Status status;
  std::size_t read = 0;
  for (; read < num_frames && status.ok(); ++read) {
    while (status.ok() && read >= handed + window) status = hand_over();
    if (!status.ok()) break;
    const double start = ThreadCpuMs();
    absl::StatusOr<FetchedFrame> frame = reader->FetchFrame(outputs.rows[read]);
    outputs.read_ms += ThreadCpuMs() - start;
    if (!frame.ok()) {
      status = frame.status();
      break;
    }
    FrameSlot& slot = slots[read % window];
    slot.info = frame->frame.info;
    slot.truth = frame->frame.ground_truth;
    queue.Push(read, *std::move(frame));
    line.Update(handed);
  }
  queue.Close();
  while (status.ok() && handed < read) {
    status = hand_over();
    line.Update(handed);
  }
  for (std::thread& thread : pool) thread.join();
  ORPOSE_RETURN_IF_ERROR(status);
  for (const FrameWorker& worker : workers) outputs.pckh_counts.Add(worker.pckh);
  outputs.pckh = PckhTables(context.skeleton, outputs.pckh_counts);
  return outputs;
}

absl::Status CheckFrameRate(const ExperimentConfig& config, const RunContext& context,
                            const FrameInfo& info) {
  const auto sequence_stage =
      std::find_if(config.stages.begin(), config.stages.end(),
                   [](const SolverStage& stage) { return stage.sequence_solver != nullptr; });
  if (sequence_stage == config.stages.end() || ClipFrameRateHz(context, info) > 0.0) {
    return absl::OkStatus();
  }
  return absl::FailedPreconditionError(absl::StrCat(
      config.dataset_path, ": sequence '", info.sequence,
      "' has no frame rate (no /labels/sequence_frame_rate_hz entry, no root attribute fps), "
      "which the sequence stage '", sequence_stage->type,
      "' needs (its temporal terms are per second); give it with --set frame_rate_hz=<Hz>"));
}

absl::Status RunSequenceStages(const ExperimentConfig& config, const RunContext& context,
                               const std::vector<FrameObservations>& observations,
                               StageOutputs* outputs, std::ostream& progress) {
  for (std::size_t s = 0; s < config.stages.size(); ++s) {
    if (config.stages[s].sequence_solver == nullptr) continue;
    for (const auto& [begin, end] : Clips(observations)) {
      ORPOSE_RETURN_IF_ERROR(CheckFrameRate(config, context, observations[begin].info));
    }
    ORPOSE_RETURN_IF_ERROR(RunSequenceStage(config, context, observations, s, outputs, progress));
  }
  return absl::OkStatus();
}

}  // namespace orpose
