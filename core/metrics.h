#ifndef ORPOSE_CORE_METRICS_H_
#define ORPOSE_CORE_METRICS_H_

#include <array>
#include <string_view>
#include <vector>

#include "Eigen/Core"
#include "core/camera.h"
#include "core/heatmap.h"
#include "core/skeleton.h"

namespace orpose {

// The paper's table columns.
inline constexpr std::array<std::string_view, 9> kGroupColumns = {
    "Hip", "Knee", "Ankle", "Shoulder", "Elbow", "Wrist", "Mean (Six)", "Others", "Mean (All)"};

// One value per column of kGroupColumns; NaN where no sample was counted. Each group column
// averages over all samples of its joints; "Mean (Six)" over all samples of the six groups'
// joints, "Others" over the other joints, "Mean (All)" over every sample.
using GroupTable = std::array<double, 9>;

// Averages per-joint samples into a GroupTable.
class GroupMean {
 public:
  explicit GroupMean(const Skeleton& skeleton);
  void Add(int joint, double value);
  GroupTable Table() const;

 private:
  std::vector<JointGroup> groups_;
  std::array<double, 7> sum_{};
  std::array<long, 7> count_{};
};

// Similarity Procrustes (rotation, translation and uniform scale, Umeyama): `predicted`
// aligned to `truth` in the least-squares sense. Both 3 × J.
Eigen::Matrix3Xd ProcrustesAlign(const Eigen::Matrix3Xd& predicted, const Eigen::Matrix3Xd& truth);

// MPJPE and PA-MPJPE (mm) accumulated over frames.
class PoseErrorAccumulator {
 public:
  explicit PoseErrorAccumulator(const Skeleton& skeleton);
  void Add(const Eigen::Matrix3Xd& predicted, const Eigen::Matrix3Xd& truth);
  GroupTable Mpjpe() const { return mpjpe_.Table(); }
  GroupTable PaMpjpe() const { return pa_mpjpe_.Table(); }
  long frames() const { return frames_; }

 private:
  GroupMean mpjpe_, pa_mpjpe_;
  long frames_ = 0;
};

// PCKh@t as the reference code computes it: per view and joint, the heatmap peak is detected
// when its distance to the projected ground truth, both in heatmap pixels, is at most
// t · 300 mm on the scale where the crop's side (the heatmap's width) is 2000 mm, i.e.
// distance / width <= t · 0.15. Joints whose truth projects behind the camera or outside
// the image are not counted. Values in percent.
inline constexpr std::array<double, 3> kPckhThresholds = {1.0 / 2, 1.0 / 6, 1.0 / 12};
inline constexpr std::array<std::string_view, 3> kPckhThresholdNames = {"1/2", "1/6", "1/12"};

// True when a heatmap point lies beyond the map's pixel edges (x or y outside
// [−0.5, size − 0.5]): a joint the crop cut off.
inline bool OutsideHeatmap(const Eigen::Vector2d& point_in_heatmap, int width, int height) {
  return !(point_in_heatmap.x() >= -0.5 && point_in_heatmap.x() <= width - 0.5 &&
           point_in_heatmap.y() >= -0.5 && point_in_heatmap.y() <= height - 0.5);
}

// PCKh as counts per joint: `counted[j]` views where joint j's truth is in the image,
// `detected[t][j]` of those within threshold t, `outside_crop[j]` of those whose truth lies
// outside the heatmap (OutsideHeatmap): joints the crop cut off, which PCKh still counts (as
// misses, unless a peak at the map's border is close enough). Integer counts add up the same in
// any order, so threads and shards can each keep their own.
struct PckhCounts {
  std::vector<long> counted;
  std::array<std::vector<long>, 3> detected;
  std::vector<long> outside_crop;
  void Add(const PckhCounts& other);
};
PckhCounts CountPckh(const HeatmapStack& heatmaps, const std::vector<Camera>& cameras,
                     const Eigen::Matrix3Xd& truth);
// The PCKh tables (percent; 0: @1/2, 1: @1/6, 2: @1/12) of `counts`.
std::array<GroupTable, 3> PckhTables(const Skeleton& skeleton, const PckhCounts& counts);
// The share (percent) of the counted joints that lie outside the crop, per group.
GroupTable OutsideCropTable(const Skeleton& skeleton, const PckhCounts& counts);

// CountPckh accumulated over frames.
class PckhAccumulator {
 public:
  explicit PckhAccumulator(const Skeleton& skeleton) : skeleton_(skeleton) {}
  void Add(const HeatmapStack& heatmaps, const std::vector<Camera>& cameras,
           const Eigen::Matrix3Xd& truth) {
    counts_.Add(CountPckh(heatmaps, cameras, truth));
  }
  GroupTable Table(int threshold_index) const;  // 0: @1/2, 1: @1/6, 2: @1/12
  GroupTable OutsideCrop() const { return OutsideCropTable(skeleton_, counts_); }
  const PckhCounts& counts() const { return counts_; }

 private:
  Skeleton skeleton_;
  PckhCounts counts_;
};

}  // namespace orpose

#endif  // ORPOSE_CORE_METRICS_H_
