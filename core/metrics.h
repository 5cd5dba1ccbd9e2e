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

class PckhAccumulator {
 public:
  explicit PckhAccumulator(const Skeleton& skeleton);
  void Add(const HeatmapStack& heatmaps, const std::vector<Camera>& cameras,
           const Eigen::Matrix3Xd& truth);
  GroupTable Table(int threshold_index) const;  // 0: @1/2, 1: @1/6, 2: @1/12

 private:
  std::array<GroupMean, 3> detected_;
};

}  // namespace orpose

#endif  // ORPOSE_CORE_METRICS_H_
