#include "experiments/run_stages.h"

#include <malloc.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <future>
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
  FrameObservations observations;  // for the sequence stages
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

// Solves one window of a clip: `clip` its frames, `initial` the previous stage's poses.
WindowResult SolveWindow(const RunContext& context, const std::vector<FrameObservations>& clip,
                         const std::vector<PoseEstimate>& initial, SequenceSolver* solver) {
  WindowResult result;
  const FrameInfo& info = clip.front().info;
  const SequenceProblem problem{context.skeleton, context.rigs[info.rig].cameras,
                                BoneLengthsOf(context, info), clip, initial,
                                ClipFrameRateHz(context, info)};
  const double start = ThreadCpuMs();
  absl::StatusOr<std::vector<SolveResult>> results = solver->SolveSequence(problem);
  result.record.cpu_ms = ThreadCpuMs() - start;
  if (!results.ok() || results->size() != clip.size()) {
    result.record.failure =
        results.ok() ? "wrong number of poses returned" : std::string(results.status().message());
    return result;
  }
  result.record.ok = true;
  if (!results->empty()) result.record.summary = results->front().summary;
  for (SolveResult& solved : *results) result.poses.push_back(std::move(solved.pose));
  return result;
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
                                            std::vector<int64_t> rows, const FrameSink& sink,
                                            std::ostream& progress) {
  const std::size_t num_stages = config.stages.size();
  const std::size_t num_frames = rows.size();
  StageOutputs outputs;
  outputs.rows = std::move(rows);
  outputs.logs.resize(num_stages);
  outputs.threads = std::max(1, config.threads);
  const bool has_sequence_stage = config.stages.back().sequence_solver != nullptr;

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
                       has_sequence_stage ? &slot.observations : nullptr);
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
                      std::move(result.poses), std::vector<bool>(num_stages, false),
                      std::move(slot.observations)};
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
    ORPOSE_RETURN_IF_ERROR(sink(std::move(frame)));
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

// Sequence stage s between the stage before it and `downstream` (see SequenceStages).
class SequenceStream {
 public:
  SequenceStream(const ExperimentConfig& config, const RunContext& context, std::size_t s,
                 FrameSink downstream)
      : config_(config),
        context_(context),
        s_(s),
        downstream_(std::move(downstream)),
        window_(static_cast<std::size_t>(std::max(config.sequence_window, 0))),
        step_(window_ > 0 ? window_ - static_cast<std::size_t>(config.sequence_overlap) : 0),
        max_in_flight_(static_cast<std::size_t>(std::max(1, config.threads))) {}

  absl::Status Add(FrameOutput frame) {
    if (received_ > 0 && frame.info.sequence != sequence_) ORPOSE_RETURN_IF_ERROR(EndClip(nullptr));
    if (received_ == 0) sequence_ = frame.info.sequence;
    inputs_.push_back({frame.observations, frame.poses[s_ - 1], frame.has_pose[s_ - 1]});
    frames_.push_back(std::move(frame));
    ++received_;
    // A window starting at k · step is one of SequenceWindows(length) whatever the clip's
    // length turns out to be, once its frames are in.
    while (window_ > 0 && received_ >= next_begin_ + window_) {
      Schedule(next_begin_, next_begin_ + window_);
      next_begin_ += step_;
    }
    return Emit(false, nullptr);
  }

  // Ends the last clip and passes every frame on.
  absl::Status Finish(std::ostream& progress) {
    if (received_ == 0) return absl::OkStatus();
    ProgressLine line(progress, absl::StrCat(config_.stages[s_].type, " windows"),
                      SequenceWindows(received_, config_.sequence_window,
                                      config_.sequence_overlap).size());
    return EndClip(&line);
  }

  const StageLog& log() const { return log_; }

 private:
  struct Input {
    FrameObservations observations;
    PoseEstimate initial;  // the previous stage's pose
    bool seeded;           // the previous stage answered
  };
  struct Window {
    std::size_t begin, end;  // frames of the clip
    std::string subject;
    std::future<WindowResult> solving;
    std::optional<WindowResult> result;
  };

  // Solves frames [begin, end) of the clip, on its own thread and solver.
  void Schedule(std::size_t begin, std::size_t end) {
    std::vector<FrameObservations> clip;
    std::vector<PoseEstimate> initial;
    bool seeded = true;
    for (std::size_t f = begin; f < end; ++f) {
      const Input& input = inputs_[f - inputs_begin_];
      clip.push_back(input.observations);
      initial.push_back(input.initial);
      seeded = seeded && input.seeded;
    }
    Window window{begin, end, clip.front().info.subject, {}, std::nullopt};
    if (!seeded) {
      window.result.emplace();
      window.result->record.failure = absl::StrCat(
          WindowName(clip), ": the previous stage failed on some of its frames");
    } else {
      while (InFlight() >= max_in_flight_) Collect(FirstInFlight(), nullptr);
      window.solving = std::async(
          std::launch::async, [this, clip = std::move(clip), initial = std::move(initial)] {
            WindowResult result = SolveWindowWithNewSolver(clip, initial);
            // The window's problem (≈ 120 KB a frame) is freed: hand its pages back, or glibc's
            // per-thread arenas keep them and the run's peak RSS drifts up with its length.
            malloc_trim(0);
            if (!result.record.ok) {
              result.record.failure = absl::StrCat(WindowName(clip), ": ", result.record.failure);
            }
            return result;
          });
    }
    windows_.push_back(std::move(window));
    ++scheduled_;
    // Frames before this window's start are no later window's input (the last window of a
    // clip may start before k · step, never before the window before it).
    while (inputs_begin_ < begin && !inputs_.empty()) {
      inputs_.pop_front();
      ++inputs_begin_;
    }
  }

  WindowResult SolveWindowWithNewSolver(const std::vector<FrameObservations>& clip,
                                        const std::vector<PoseEstimate>& initial) const {
    absl::StatusOr<SolverStage> stage = CreateSolverStage(config_.stage_configs[s_]);
    if (!stage.ok()) {
      WindowResult failed;
      failed.record.failure = std::string(stage.status().message());
      return failed;
    }
    return SolveWindow(context_, clip, initial, stage->sequence_solver.get());
  }

  static std::string WindowName(const std::vector<FrameObservations>& clip) {
    return absl::StrCat("sequence '", clip.front().info.sequence, "', frames ",
                        clip.front().info.frame_in_sequence, "–",
                        clip.back().info.frame_in_sequence);
  }

  std::size_t InFlight() const {
    std::size_t count = 0;
    for (const Window& window : windows_) count += window.solving.valid();
    return count;
  }
  Window& FirstInFlight() {
    for (Window& window : windows_) {
      if (window.solving.valid()) return window;
    }
    return windows_.front();  // not reached: InFlight() > 0
  }

  void Collect(Window& window, ProgressLine* line) {
    if (window.result.has_value()) return;
    while (window.solving.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      if (line != nullptr) line->Update(retired_);
    }
    window.result = window.solving.get();
  }

  // The end of the frames windows_[i] answers; unknown until the next window or the clip's
  // end is known. Overlaps are split at their middle (SequenceWindows).
  std::optional<std::size_t> KeepEnd(std::size_t i) const {
    if (i + 1 < windows_.size()) return (windows_[i + 1].begin + windows_[i].end) / 2;
    if (clip_ended_) return windows_[i].end;
    return std::nullopt;
  }

  // The front window into the stage's log (windows retire in clip order).
  void Retire(std::size_t keep_end, ProgressLine* line) {
    Window& window = windows_.front();
    Collect(window, line);
    const SolveRecord& record = window.result->record;
    log_.time_ms += record.cpu_ms;
    if (record.ok) {
      RecordSummary(record.summary, &log_);
      const std::vector<double>& estimated = record.summary.estimated_bone_lengths_mm;
      if (!estimated.empty()) {
        auto& [sums, solves] = log_.estimated_bone_lengths_mm[window.subject];
        sums.resize(estimated.size(), 0.0);
        for (std::size_t b = 0; b < estimated.size(); ++b) sums[b] += estimated[b];
        ++solves;
      }
    } else {
      RecordFailure(record.failure, static_cast<long>(keep_end - retired_keep_begin_), &log_);
    }
    retired_keep_begin_ = keep_end;
    windows_.pop_front();
    ++retired_;
  }

  // Passes on the frames whose window is solved, in order; with `wait`, waits for them.
  absl::Status Emit(bool wait, ProgressLine* line) {
    while (!frames_.empty() && !windows_.empty()) {
      const std::size_t f = emitted_;
      std::optional<std::size_t> keep_end = KeepEnd(0);
      while (keep_end.has_value() && f >= *keep_end) {
        Retire(*keep_end, line);
        if (windows_.empty()) return absl::OkStatus();
        keep_end = KeepEnd(0);
      }
      if (!keep_end.has_value()) return absl::OkStatus();
      Window& owner = windows_.front();
      if (!owner.result.has_value()) {
        if (!wait && owner.solving.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
          return absl::OkStatus();
        }
        Collect(owner, line);
      }
      FrameOutput& frame = frames_.front();
      if (owner.result->record.ok) {
        frame.poses[s_] = owner.result->poses[f - owner.begin];
        frame.has_pose[s_] = true;
      } else {  // the previous stage's pose
        frame.poses[s_] = frame.poses[s_ - 1];
        frame.has_pose[s_] = frame.has_pose[s_ - 1];
      }
      ORPOSE_RETURN_IF_ERROR(downstream_(std::move(frame)));
      frames_.pop_front();
      ++emitted_;
    }
    return absl::OkStatus();
  }

  // The clip is complete: its last windows, then every frame passed on.
  absl::Status EndClip(ProgressLine* line) {
    const std::vector<SequenceWindow> windows =
        SequenceWindows(received_, config_.sequence_window, config_.sequence_overlap);
    if (scheduled_ > windows.size()) return absl::InternalError("sequence windows out of step");
    for (std::size_t k = scheduled_; k < windows.size(); ++k) {
      Schedule(windows[k].begin, windows[k].end);
    }
    clip_ended_ = true;
    ORPOSE_RETURN_IF_ERROR(Emit(true, line));
    while (!windows_.empty()) Retire(KeepEnd(0).value_or(received_), line);
    sequence_.clear();
    received_ = next_begin_ = scheduled_ = retired_ = emitted_ = retired_keep_begin_ = 0;
    clip_ended_ = false;
    inputs_.clear();
    inputs_begin_ = 0;
    frames_.clear();
    return absl::OkStatus();
  }

  const ExperimentConfig& config_;
  const RunContext& context_;
  std::size_t s_;
  FrameSink downstream_;
  std::size_t window_, step_, max_in_flight_;
  StageLog log_;
  // The current clip.
  std::string sequence_;
  std::size_t received_ = 0;    // its frames so far
  std::size_t next_begin_ = 0;  // the start of its next window
  std::size_t scheduled_ = 0, retired_ = 0;  // its windows
  std::size_t emitted_ = 0;     // frames passed on
  std::size_t retired_keep_begin_ = 0;
  bool clip_ended_ = false;
  std::deque<Input> inputs_;  // from frame inputs_begin_: the inputs of windows to come
  std::size_t inputs_begin_ = 0;
  std::deque<FrameOutput> frames_;  // from frame emitted_: not passed on yet
  std::deque<Window> windows_;      // scheduled, not retired
};

SequenceStages::SequenceStages(SequenceStages&&) noexcept = default;
SequenceStages& SequenceStages::operator=(SequenceStages&&) noexcept = default;
SequenceStages::~SequenceStages() = default;

SequenceStages SequenceStages::Create(const ExperimentConfig& config, const RunContext& context,
                                      FrameSink sink) {
  SequenceStages stages;
  stages.streams_.resize(config.stages.size());
  for (std::size_t s = config.stages.size(); s-- > 0;) {
    if (config.stages[s].sequence_solver == nullptr) break;
    stages.streams_[s] = std::make_unique<SequenceStream>(config, context, s, std::move(sink));
    sink = [stream = stages.streams_[s].get()](FrameOutput frame) {
      return stream->Add(std::move(frame));
    };
  }
  stages.input_ = std::move(sink);
  return stages;
}

absl::Status SequenceStages::Finish(std::ostream& progress, StageOutputs* outputs) {
  for (std::size_t s = 0; s < streams_.size(); ++s) {
    if (streams_[s] == nullptr) continue;
    ORPOSE_RETURN_IF_ERROR(streams_[s]->Finish(progress));
    outputs->logs[s] = streams_[s]->log();
  }
  return absl::OkStatus();
}
}  // namespace orpose
