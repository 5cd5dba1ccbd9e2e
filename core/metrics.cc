#include "core/metrics.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "Eigen/Dense"
#include "Eigen/Geometry"

namespace orpose {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Programmer error (shapes that the caller validated): not user input.
void CheckShape(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "orpose metrics: programmer error: %s\n", what);
    std::abort();
  }
}

int GroupIndex(JointGroup group) { return static_cast<int>(group); }

}  // namespace

GroupMean::GroupMean(const Skeleton& skeleton) : groups_(skeleton.groups) {}

void GroupMean::Add(int joint, double value) {
  CheckShape(joint >= 0 && joint < static_cast<int>(groups_.size()), "joint index out of range");
  const int g = GroupIndex(groups_[joint]);
  sum_[g] += value;
  ++count_[g];
}

GroupTable GroupMean::Table() const {
  GroupTable table;
  auto mean = [](double sum, long count) { return count > 0 ? sum / count : kNaN; };
  double six_sum = 0.0;
  long six_count = 0;
  for (int g = 0; g < 6; ++g) {
    table[g] = mean(sum_[g], count_[g]);
    six_sum += sum_[g];
    six_count += count_[g];
  }
  const int other = GroupIndex(JointGroup::kOther);
  table[6] = mean(six_sum, six_count);
  table[7] = mean(sum_[other], count_[other]);
  table[8] = mean(six_sum + sum_[other], six_count + count_[other]);
  return table;
}

Eigen::Matrix3Xd ProcrustesAlign(const Eigen::Matrix3Xd& predicted, const Eigen::Matrix3Xd& truth) {
  CheckShape(predicted.cols() == truth.cols() && predicted.cols() > 0,
             "ProcrustesAlign needs two 3 x J matrices of the same J > 0");
  const Eigen::Vector3d mean_predicted = predicted.rowwise().mean();
  if (!((predicted.colwise() - mean_predicted).squaredNorm() > 0.0)) {
    return truth.rowwise().mean().replicate(1, predicted.cols());  // no shape to align
  }
  // Umeyama's similarity s R p + t minimising Σ |s R p_j + t − q_j|², without reflection.
  const Eigen::Matrix4d truth_from_predicted = Eigen::umeyama(predicted, truth, true);
  return (truth_from_predicted.topLeftCorner<3, 3>() * predicted).colwise() +
         truth_from_predicted.topRightCorner<3, 1>();
}

PoseErrorAccumulator::PoseErrorAccumulator(const Skeleton& skeleton)
    : mpjpe_(skeleton), pa_mpjpe_(skeleton) {}

void PoseErrorAccumulator::Add(const Eigen::Matrix3Xd& predicted, const Eigen::Matrix3Xd& truth) {
  CheckShape(predicted.cols() == truth.cols(), "predicted and truth poses differ in joint count");
  const Eigen::Matrix3Xd aligned = ProcrustesAlign(predicted, truth);
  for (int j = 0; j < predicted.cols(); ++j) {
    mpjpe_.Add(j, (predicted.col(j) - truth.col(j)).norm());
    pa_mpjpe_.Add(j, (aligned.col(j) - truth.col(j)).norm());
  }
  ++frames_;
}

void PckhCounts::Add(const PckhCounts& other) {
  if (other.counted.empty()) return;  // e.g. a worker that saw no frame with ground truth
  if (counted.empty()) {
    *this = other;
    return;
  }
  CheckShape(other.counted.size() == counted.size(), "PCKh counts differ in joint count");
  for (std::size_t j = 0; j < counted.size(); ++j) {
    counted[j] += other.counted[j];
    outside_crop[j] += other.outside_crop[j];
    for (std::size_t t = 0; t < detected.size(); ++t) detected[t][j] += other.detected[t][j];
  }
}

PckhCounts CountPckh(const HeatmapStack& heatmaps, const std::vector<Camera>& cameras,
                     const Eigen::Matrix3Xd& truth) {
  CheckShape(heatmaps.views() == static_cast<int>(cameras.size()),
             "PCKh: heatmap views and cameras differ in count");
  CheckShape(heatmaps.joints() == truth.cols(), "PCKh: heatmap joints and truth differ in count");
  PckhCounts counts;
  counts.counted.assign(heatmaps.joints(), 0);
  counts.outside_crop.assign(heatmaps.joints(), 0);
  for (std::vector<long>& detected : counts.detected) detected.assign(heatmaps.joints(), 0);
  const double width = heatmaps.width();
  for (int v = 0; v < heatmaps.views(); ++v) {
    for (int j = 0; j < heatmaps.joints(); ++j) {
      const std::optional<Eigen::Vector2d> pixel = cameras[v].Project(truth.col(j));
      if (!pixel || !cameras[v].IsInImage(*pixel)) continue;
      const Eigen::Vector2d truth_in_heatmap = heatmaps.ImageToHeatmap(v, *pixel);
      ++counts.counted[j];
      if (OutsideHeatmap(truth_in_heatmap, heatmaps.width(), heatmaps.height())) {
        ++counts.outside_crop[j];
      }
      // Normalised by the crop's side: the heatmap width stands for 2000 mm, 300 mm = 0.15.
      const double error =
          (FindPeak(heatmaps, v, j).pixel_in_heatmap - truth_in_heatmap).norm() / width;
      for (std::size_t t = 0; t < kPckhThresholds.size(); ++t) {
        if (error <= kPckhThresholds[t] * 0.15) ++counts.detected[t][j];
      }
    }
  }
  return counts;
}

namespace {

// Percent of `counted` that `hits` are, per group (sums of 0 and 100 are exact, so the order
// of adding is free).
GroupTable PercentTable(const Skeleton& skeleton, const std::vector<long>& counted,
                        const std::vector<long>& hits) {
  GroupMean mean(skeleton);
  for (std::size_t j = 0; j < counted.size(); ++j) {
    for (long k = 0; k < counted[j]; ++k) {
      mean.Add(static_cast<int>(j), k < hits[j] ? 100.0 : 0.0);
    }
  }
  return mean.Table();
}

}  // namespace

std::array<GroupTable, 3> PckhTables(const Skeleton& skeleton, const PckhCounts& counts) {
  std::array<GroupTable, 3> tables;
  for (std::size_t t = 0; t < tables.size(); ++t) {
    tables[t] = PercentTable(skeleton, counts.counted, counts.detected[t]);
  }
  return tables;
}

GroupTable OutsideCropTable(const Skeleton& skeleton, const PckhCounts& counts) {
  return PercentTable(skeleton, counts.counted, counts.outside_crop);
}

GroupTable PckhAccumulator::Table(int threshold_index) const {
  CheckShape(threshold_index >= 0 && threshold_index < 3, "PCKh threshold index out of range");
  return PckhTables(skeleton_, counts_)[threshold_index];
}

}  // namespace orpose
