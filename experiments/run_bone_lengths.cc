#include "experiments/run_bone_lengths.h"

#include <algorithm>
#include <atomic>
#include <optional>
#include <thread>
#include <utility>

#include "core/status_macros.h"
#include "solvers/pose_solver.h"

namespace orpose {
namespace {

// One frame of the first pass: its group and its confident bones' lengths.
struct FrameLengths {
  std::string group;
  std::vector<std::optional<double>> lengths_mm;
};

// Decodes a fetched frame and triangulates its 2D evidence (any thread: no HDF5 call).
absl::StatusOr<FrameLengths> MeasureFrame(const BoneLengthEstimator& estimator,
                                          const std::vector<CameraRig>& rigs,
                                          const DatasetReader& reader, FetchedFrame* fetched) {
  ORPOSE_RETURN_IF_ERROR(reader.DecodeFrame(fetched));
  const Frame& frame = fetched->frame;
  const FrameObservations observations = ExtractObservations(frame);
  ORPOSE_ASSIGN_OR_RETURN(
      const bool use_keypoints,
      UseKeypoints(ObservationSource::kAuto, frame, "bone_lengths: estimate"));
  return FrameLengths{
      BoneLengthGroup(frame.info),
      estimator.FrameBoneLengths(rigs[frame.info.rig].cameras,
                                 use_keypoints ? observations.keypoint_peaks : observations.peaks)};
}

}  // namespace

std::string BoneLengthGroup(const FrameInfo& info) {
  return info.subject.empty() ? info.sequence : info.subject;
}

absl::StatusOr<std::map<std::string, BoneLengthEstimator::Estimate>> EstimateRunBoneLengths(
    const Skeleton& skeleton, const std::vector<CameraRig>& rigs,
    const std::vector<double>& template_mm, DatasetReader* reader,
    const std::vector<int64_t>& rows, int threads) {
  BoneLengthEstimator estimator(skeleton, BoneLengthEstimateOptions{});
  const int workers = std::max(1, threads);
  const std::size_t block = 4 * static_cast<std::size_t>(workers);  // frames per block
  // Block k is decoded and triangulated by the workers while this thread (the only one that
  // calls HDF5) fetches block k + 1; the frames' lengths are then added in frame order, and
  // errors come in frame order too.
  struct Block {
    std::vector<FetchedFrame> frames;
    absl::Status status;  // of the fetch that ended the block early
  };
  auto fetch = [&](std::size_t begin) {
    Block fetched;
    for (std::size_t i = begin; i < std::min(rows.size(), begin + block); ++i) {
      absl::StatusOr<FetchedFrame> frame = reader->FetchFrame(rows[i]);
      if (!frame.ok()) {
        fetched.status = frame.status();
        break;
      }
      fetched.frames.push_back(*std::move(frame));
    }
    return fetched;
  };
  Block current = fetch(0);
  for (std::size_t begin = 0; begin < rows.size(); begin += block) {
    std::vector<absl::StatusOr<FrameLengths>> measured(current.frames.size(),
                                                       absl::UnknownError("not measured"));
    std::atomic<std::size_t> next_frame{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < std::min<int>(workers, current.frames.size()); ++t) {
      pool.emplace_back([&] {
        for (std::size_t i = next_frame++; i < measured.size(); i = next_frame++) {
          measured[i] = MeasureFrame(estimator, rigs, *reader, &current.frames[i]);
          // Freed here, by the thread that decoded it: the next frame reuses its pages.
          current.frames[i] = FetchedFrame();
        }
      });
    }
    Block next = current.status.ok() ? fetch(begin + block) : Block{};
    for (std::thread& thread : pool) thread.join();
    for (absl::StatusOr<FrameLengths>& frame : measured) {
      ORPOSE_RETURN_IF_ERROR(frame.status());
      estimator.AddBoneLengths(frame->group, frame->lengths_mm);
    }
    ORPOSE_RETURN_IF_ERROR(current.status);
    current = std::move(next);
  }
  return estimator.Estimates(template_mm);
}

}  // namespace orpose
