#ifndef ORPOSE_EXPERIMENTS_RUN_BONE_LENGTHS_H_
#define ORPOSE_EXPERIMENTS_RUN_BONE_LENGTHS_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/frame.h"
#include "core/skeleton.h"
#include "io/dataset.h"
#include "solvers/bone_length_estimate.h"

namespace orpose {

// Whose lengths a frame takes under `bone_lengths: estimate`: its subject, or its sequence
// when the frame names no subject.
std::string BoneLengthGroup(const FrameInfo& info);

// `bone_lengths: estimate`: a first pass over `rows` that triangulates each frame's 2D
// evidence as the frame stages would read it (keypoints or heatmap peaks, `observations:
// auto`; the heatmaps before any fusion, which itself needs lengths) and returns per
// BoneLengthGroup the median length of each confident bone (solvers/bone_length_estimate.h,
// default thresholds), the template where a bone has too few confident frames. The frames
// are decoded and triangulated on `threads` workers (the reader stays on the calling thread)
// and added in frame order: the same estimates, bit for bit, for any thread count.
absl::StatusOr<std::map<std::string, BoneLengthEstimator::Estimate>> EstimateRunBoneLengths(
    const Skeleton& skeleton, const std::vector<CameraRig>& rigs,
    const std::vector<double>& template_mm, DatasetReader* reader,
    const std::vector<int64_t>& rows, int threads);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_RUN_BONE_LENGTHS_H_
