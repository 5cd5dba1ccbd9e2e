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

PckhAccumulator::PckhAccumulator(const Skeleton& skeleton)
    : detected_{GroupMean(skeleton), GroupMean(skeleton), GroupMean(skeleton)} {}

void PckhAccumulator::Add(const HeatmapStack& heatmaps, const std::vector<Camera>& cameras,
                          const Eigen::Matrix3Xd& truth) {
  CheckShape(heatmaps.views() == static_cast<int>(cameras.size()),
             "PCKh: heatmap views and cameras differ in count");
  CheckShape(heatmaps.joints() == truth.cols(), "PCKh: heatmap joints and truth differ in count");
  const double width = heatmaps.width();
  for (int v = 0; v < heatmaps.views(); ++v) {
    for (int j = 0; j < heatmaps.joints(); ++j) {
      const std::optional<Eigen::Vector2d> pixel = cameras[v].Project(truth.col(j));
      if (!pixel || !cameras[v].IsInImage(*pixel)) continue;
      const Eigen::Vector2d truth_in_heatmap = heatmaps.ImageToHeatmap(v, *pixel);
      const HeatmapPeak peak = FindPeak(heatmaps, v, j);
      // Normalised by the crop's side: the heatmap width stands for 2000 mm, 300 mm = 0.15.
      const double error = (peak.pixel_in_heatmap - truth_in_heatmap).norm() / width;
      for (int t = 0; t < 3; ++t) {
        detected_[t].Add(j, error <= kPckhThresholds[t] * 0.15 ? 100.0 : 0.0);
      }
    }
  }
}

GroupTable PckhAccumulator::Table(int threshold_index) const {
  CheckShape(threshold_index >= 0 && threshold_index < 3, "PCKh threshold index out of range");
  return detected_[threshold_index].Table();
}

}  // namespace orpose
