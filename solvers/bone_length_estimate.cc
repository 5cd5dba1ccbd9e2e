#include "solvers/bone_length_estimate.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace orpose {
namespace {

// The median of `values` (not empty); the mean of the middle two for an even count.
double Median(std::vector<double> values) {
  const std::size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  const double upper = values[middle];
  if (values.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + middle));
}

}  // namespace

void BoneLengthEstimator::AddFrame(const std::string& group, const std::vector<Camera>& cameras,
                                   const std::vector<std::vector<HeatmapPeak>>& peaks) {
  AddBoneLengths(group, FrameBoneLengths(cameras, peaks));
}

std::vector<std::optional<double>> BoneLengthEstimator::FrameBoneLengths(
    const std::vector<Camera>& cameras, const std::vector<std::vector<HeatmapPeak>>& peaks) const {
  const int num_joints = skeleton_.num_joints();
  std::vector<std::optional<Eigen::Vector3d>> joints(num_joints);
  for (int j = 0; j < num_joints; ++j) {
    std::vector<Observation2D> observations;
    for (std::size_t v = 0; v < peaks.size() && v < cameras.size(); ++v) {
      if (j >= static_cast<int>(peaks[v].size())) continue;
      const HeatmapPeak& peak = peaks[v][j];
      if (!(peak.value >= options_.min_peak_value) || !peak.pixel_in_image.allFinite()) continue;
      observations.push_back({static_cast<int>(v), peak.pixel_in_image, peak.value});
    }
    if (static_cast<int>(observations.size()) < options_.min_views) continue;
    const absl::StatusOr<TriangulatedPoint> point =
        TriangulateRobust(cameras, observations, options_.triangulation);
    if (!point.ok() || static_cast<int>(point->inlier_views.size()) < options_.min_views ||
        !(point->mean_reprojection_error_px <= options_.max_reprojection_px)) {
      continue;
    }
    joints[j] = point->point_in_world;
  }
  std::vector<std::optional<double>> lengths(skeleton_.num_bones());
  for (int b = 0; b < skeleton_.num_bones(); ++b) {
    const Bone& bone = skeleton_.bones[b];
    if (!joints[bone.parent].has_value() || !joints[bone.child].has_value()) continue;
    lengths[b] = (*joints[bone.child] - *joints[bone.parent]).norm();
  }
  return lengths;
}

void BoneLengthEstimator::AddBoneLengths(const std::string& group,
                                         const std::vector<std::optional<double>>& lengths) {
  std::vector<std::vector<double>>& samples = samples_[group];
  samples.resize(skeleton_.num_bones());
  for (std::size_t b = 0; b < samples.size() && b < lengths.size(); ++b) {
    if (lengths[b].has_value()) samples[b].push_back(*lengths[b]);
  }
}

std::map<std::string, BoneLengthEstimator::Estimate> BoneLengthEstimator::Estimates(
    const std::vector<double>& template_mm) const {
  std::map<std::string, Estimate> estimates;
  for (const auto& [group, samples] : samples_) {
    Estimate& estimate = estimates[group];
    estimate.lengths_mm = template_mm;
    estimate.samples.assign(template_mm.size(), 0);
    for (std::size_t b = 0; b < samples.size() && b < template_mm.size(); ++b) {
      estimate.samples[b] = static_cast<long>(samples[b].size());
      if (estimate.samples[b] >= options_.min_samples) estimate.lengths_mm[b] = Median(samples[b]);
    }
  }
  return estimates;
}

}  // namespace orpose
