#ifndef ORPOSE_SOLVERS_BONE_LENGTH_ESTIMATE_H_
#define ORPOSE_SOLVERS_BONE_LENGTH_ESTIMATE_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/heatmap.h"
#include "core/skeleton.h"
#include "solvers/triangulation.h"

namespace orpose {

// Which triangulated bones count as confident. A joint is confident when TriangulateRobust of
// its views with peak value >= min_peak_value keeps at least min_views inliers and their mean
// reprojection error is at most max_reprojection_px; a bone when both its joints are.
struct BoneLengthEstimateOptions {
  double min_peak_value = 0.5;       // a view's peak (confidence) below this is left out; 0.5
  int min_views = 3;                 // inlier views a confident joint needs; 3
  double max_reprojection_px = 6.0;  // mean reprojection error of a confident joint, px; 6
  int min_samples = 20;              // fewer confident frames: the bone keeps its template; 20
  RobustTriangulationOptions triangulation;  // inlier threshold 25 px
};

// The subject's own limb lengths from a first pass: per group (a subject, or a sequence),
// the median over its frames of each confident bone's triangulated length.
class BoneLengthEstimator {
 public:
  BoneLengthEstimator(const Skeleton& skeleton, const BoneLengthEstimateOptions& options)
      : skeleton_(skeleton), options_(options) {}

  // Triangulates one frame's joints from `peaks` ([view][joint], pixel_in_image and value)
  // seen by `cameras` (the frame's rig) and adds each confident bone's length to `group`'s
  // samples.
  void AddFrame(const std::string& group, const std::vector<Camera>& cameras,
                const std::vector<std::vector<HeatmapPeak>>& peaks);
  // AddFrame in two steps, so that the costly one can run on several threads at once:
  // FrameBoneLengths triangulates (const, no state) and gives one length per bone, none for a
  // bone that is not confident; AddBoneLengths adds them to `group`'s samples.
  std::vector<std::optional<double>> FrameBoneLengths(
      const std::vector<Camera>& cameras, const std::vector<std::vector<HeatmapPeak>>& peaks) const;
  void AddBoneLengths(const std::string& group, const std::vector<std::optional<double>>& lengths);

  struct Estimate {
    std::vector<double> lengths_mm;  // one per bone: the median, or the template's value
    std::vector<long> samples;       // confident frames per bone
  };
  // Per group with samples: the median of each bone with at least min_samples confident
  // frames, `template_mm` for the others.
  std::map<std::string, Estimate> Estimates(const std::vector<double>& template_mm) const;

 private:
  const Skeleton& skeleton_;
  const BoneLengthEstimateOptions options_;
  std::map<std::string, std::vector<std::vector<double>>> samples_;  // [group][bone][frame]
};

}  // namespace orpose

#endif  // ORPOSE_SOLVERS_BONE_LENGTH_ESTIMATE_H_
