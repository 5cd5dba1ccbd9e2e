#include "solvers/sequence_refine_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "ceres/manifold.h"
#include "ceres/problem.h"
#include "core/status_macros.h"
#include "factors/imu_orientation_factor.h"
#include "factors/keypoint_factor.h"
#include "factors/limb_length_factor.h"
#include "factors/temporal_factor.h"

namespace orpose {
namespace {

constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

using PeakTable = std::vector<std::vector<HeatmapPeak>>;  // [view][joint]

// Per frame the peaks `source` selects: the heatmap maxima or the keypoints.
absl::StatusOr<std::vector<const PeakTable*>> SelectPeaks(const SequenceProblem& problem,
                                                          ObservationSource source) {
  std::vector<const PeakTable*> selected;
  for (size_t t = 0; t < problem.frames.size(); ++t) {
    const FrameObservations& frame = problem.frames[t];
    ORPOSE_ASSIGN_OR_RETURN(
        const bool use_keypoints,
        UseKeypoints(source, !frame.keypoint_peaks.empty(),
                     !frame.peaks.empty() && !frame.heatmaps_from_keypoints,
                     absl::StrCat("sequence_refine: frame ", t)));
    selected.push_back(use_keypoints ? &frame.keypoint_peaks : &frame.peaks);
  }
  return selected;
}

absl::Status ValidateSequence(const SequenceProblem& problem,
                              const std::vector<const PeakTable*>& peaks) {
  const Skeleton& skeleton = problem.skeleton;
  const int num_joints = skeleton.num_joints();
  const int num_views = static_cast<int>(problem.cameras.size());
  if (problem.initial.size() != problem.frames.size()) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "sequence_refine: %d initial poses for %d frames; it refines the previous pipeline "
        "stage's answers, so put a stage such as triangulate or orpsm before it",
        problem.initial.size(), problem.frames.size()));
  }
  if (static_cast<int>(problem.bone_lengths_mm.size()) != skeleton.num_bones()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("sequence_refine: %d bone lengths for the %d bones of skeleton '%s'",
                        problem.bone_lengths_mm.size(), skeleton.num_bones(), skeleton.name));
  }
  for (size_t t = 0; t < problem.frames.size(); ++t) {
    const Eigen::Matrix3Xd& seed = problem.initial[t].joints;
    if (seed.cols() != num_joints || !seed.allFinite()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "sequence_refine: initial pose %d has %d joints (skeleton '%s': %d) or non-finite "
          "coordinates",
          t, seed.cols(), skeleton.name, num_joints));
    }
    const FrameObservations& frame = problem.frames[t];
    bool peaks_ok = static_cast<int>(peaks[t]->size()) == num_views;
    for (const auto& view_peaks : *peaks[t]) {
      peaks_ok = peaks_ok && static_cast<int>(view_peaks.size()) == num_joints;
    }
    if (!peaks_ok) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "sequence_refine: frame %d (%s #%d) does not have peaks for %d views × %d joints", t,
          frame.info.sequence, frame.info.frame_in_sequence, num_views, num_joints));
    }
    const int imu_columns = frame.imu_directions.cols();
    if (imu_columns != 0 && imu_columns != skeleton.num_imu_limbs()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "sequence_refine: frame %d has %d IMU directions; skeleton '%s' has %d IMU limbs", t,
          imu_columns, skeleton.name, skeleton.num_imu_limbs()));
    }
  }
  return absl::OkStatus();
}

// Frames between which the temporal chain continues: same clip, increasing frame number.
// Returns the gap in frames, 0 where the chain breaks.
int64_t FrameGap(const FrameInfo& previous, const FrameInfo& current) {
  if (previous.sequence != current.sequence) return 0;
  const int64_t gap = current.frame_in_sequence - previous.frame_in_sequence;
  return gap > 0 ? gap : 0;
}

// The model of a `temporal:` mapping: sets it with its default σ and returns its σ key. The
// per-frame key of old configs and the other model's key are errors.
absl::StatusOr<const char*> ReadTemporalModel(const ConfigNode& term,
                                              SequenceRefineOptions* options) {
  using Model = SequenceRefineOptions::TemporalModel;
  std::string model = "acceleration";
  ORPOSE_RETURN_IF_ERROR(term.GetEnum("model", {"velocity", "acceleration"}, &model));
  const bool velocity = model == "velocity";
  if (term.Has("sigma_mm")) {
    return term.Error("sigma_mm",
                      "the temporal prior is stated per second now: sigma_mm_per_s2 "
                      "(acceleration, mm/s²) or sigma_mm_per_s (velocity, mm/s); σ mm/frame² "
                      "at R frames/s is σ·R² mm/s², σ mm/frame is σ·R mm/s");
  }
  const char* key = velocity ? "sigma_mm_per_s" : "sigma_mm_per_s2";
  const char* other = velocity ? "sigma_mm_per_s2" : "sigma_mm_per_s";
  if (term.Has(other)) {
    return term.Error(other, absl::StrCat("is the σ of the ", velocity ? "acceleration" : "velocity",
                                          " model; model ", model, " takes ", key));
  }
  options->temporal_model = velocity ? Model::kVelocity : Model::kAcceleration;
  options->temporal.sigma = velocity ? SequenceRefineOptions::kDefaultVelocitySigma
                                     : SequenceRefineOptions::kDefaultAccelerationSigma;
  return key;
}

}  // namespace

SequenceRefineOptions::SequenceRefineOptions() {
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver.max_num_iterations = 50;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
}

absl::StatusOr<SequenceRefineOptions> SequenceRefineOptions::FromConfig(const ConfigNode& node) {
  SequenceRefineOptions options;
  ORPOSE_RETURN_IF_ERROR(ReadTermOptions(node, "keypoint", "sigma_px", &options.keypoint));
  std::string observations = "auto";
  ORPOSE_RETURN_IF_ERROR(node.GetEnum(
      "observations", {std::begin(kObservationSourceNames), std::end(kObservationSourceNames)},
      &observations));
  ORPOSE_ASSIGN_OR_RETURN(options.observations, ParseObservationSource(observations));
  ORPOSE_RETURN_IF_ERROR(node.GetInRange("min_confidence", 0.0, 1e12, &options.min_confidence));
  ORPOSE_RETURN_IF_ERROR(ReadTermOptions(
      node, "limb_length", "sigma_mm", &options.limb_length, [&options](const ConfigNode& term) {
        ORPOSE_RETURN_IF_ERROR(term.Get("estimate", &options.estimate_limb_lengths));
        return term.GetInRange("template_sigma_mm", 1e-6, 1e6,
                               &options.limb_length_template_sigma_mm);
      }));
  options.imu_orientation.sigma /= kRadiansPerDegree;
  ORPOSE_RETURN_IF_ERROR(
      ReadTermOptions(node, "imu_orientation", "sigma_deg", &options.imu_orientation));
  options.imu_orientation.sigma *= kRadiansPerDegree;
  const char* temporal_sigma_key = "sigma_mm_per_s2";
  if (node.Has("temporal")) {
    ORPOSE_ASSIGN_OR_RETURN(const ConfigNode term, node.Child("temporal"));
    ORPOSE_ASSIGN_OR_RETURN(temporal_sigma_key, ReadTemporalModel(term, &options));
  }
  ORPOSE_RETURN_IF_ERROR(ReadTermOptions(node, "temporal", temporal_sigma_key, &options.temporal,
                                         [](const ConfigNode& term) {
                                           std::string model = "acceleration";  // read above
                                           return term.GetEnum(
                                               "model", {"velocity", "acceleration"}, &model);
                                         }));
  if (node.Has("imu_offset")) {
    ORPOSE_ASSIGN_OR_RETURN(const ConfigNode offset, node.Child("imu_offset"));
    ORPOSE_RETURN_IF_ERROR(offset.Get("enabled", &options.estimate_imu_offsets));
    double prior_sigma_deg = options.imu_offset_prior_sigma / kRadiansPerDegree;
    ORPOSE_RETURN_IF_ERROR(offset.GetInRange("prior_sigma_deg", 1e-6, 180.0, &prior_sigma_deg));
    options.imu_offset_prior_sigma = prior_sigma_deg * kRadiansPerDegree;
    ORPOSE_RETURN_IF_ERROR(offset.CheckNoUnknownKeys());
  }
  ORPOSE_RETURN_IF_ERROR(ReadCeresSolverOptions(node, &options.solver));
  ORPOSE_RETURN_IF_ERROR(node.CheckNoUnknownKeys());
  return options;
}

absl::StatusOr<std::vector<SolveResult>> SequenceRefineSolver::SolveSequence(
    const SequenceProblem& problem) {
  const auto start = std::chrono::steady_clock::now();
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<const PeakTable*> peaks,
                          SelectPeaks(problem, options_.observations));
  ORPOSE_RETURN_IF_ERROR(ValidateSequence(problem, peaks));
  const bool temporal = options_.temporal.weight > 0.0;
  if (temporal && !(problem.frame_rate_hz > 0.0 && std::isfinite(problem.frame_rate_hz))) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "sequence_refine: frame_rate_hz is %g (unknown); the temporal prior is per second, so "
        "it needs the frames per second of frame_in_sequence: give it with "
        "--set frame_rate_hz=<Hz>, or drop the prior with temporal.weight: 0",
        problem.frame_rate_hz));
  }
  imu_offsets_.clear();
  const Skeleton& skeleton = problem.skeleton;
  const int num_joints = skeleton.num_joints();
  const int num_views = static_cast<int>(problem.cameras.size());
  const int num_frames = static_cast<int>(problem.frames.size());
  if (num_frames == 0) return std::vector<SolveResult>{};

  // Parameter blocks: frame t, joint j at poses[t].col(j); per IMU limb an offset (x, y, z, w).
  std::vector<Eigen::Matrix3Xd> poses(num_frames);
  for (int t = 0; t < num_frames; ++t) poses[t] = problem.initial[t].joints;
  std::vector<Eigen::Vector4d> offsets(
      options_.estimate_imu_offsets ? skeleton.num_imu_limbs() : 0, Eigen::Vector4d(0, 0, 0, 1));

  LossPool losses;
  ceres::EigenQuaternionManifold quaternion_manifold;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  for (int t = 0; t < num_frames; ++t) {
    for (int j = 0; j < num_joints; ++j) ceres_problem.AddParameterBlock(poses[t].col(j).data(), 3);
  }
  for (Eigen::Vector4d& offset : offsets) {
    ceres_problem.AddParameterBlock(offset.data(), 4, &quaternion_manifold);
    ceres_problem.AddResidualBlock(RotationPriorFactor::Create(options_.imu_offset_prior_sigma),
                                   nullptr, offset.data());
  }

  // Per subject of the call one length per bone, seeded by and tied to the given lengths.
  std::vector<std::string> subjects;
  std::vector<int> subject_of_frame(num_frames, 0);
  std::vector<std::vector<double>> lengths;
  if (options_.estimate_limb_lengths) {
    for (int t = 0; t < num_frames; ++t) {
      const std::string& subject = problem.frames[t].info.subject;
      const auto found = std::find(subjects.begin(), subjects.end(), subject);
      subject_of_frame[t] = static_cast<int>(found - subjects.begin());
      if (found == subjects.end()) subjects.push_back(subject);
    }
    lengths.assign(subjects.size(), problem.bone_lengths_mm);
    for (std::vector<double>& subject_lengths : lengths) {
      for (int b = 0; b < skeleton.num_bones(); ++b) {
        double* length = &subject_lengths[b];
        *length = std::max(*length, 1.0);  // inside the bound below
        ceres_problem.AddParameterBlock(length, 1);
        ceres_problem.SetParameterLowerBound(length, 0, 1.0);  // mm
        ceres_problem.AddResidualBlock(
            LimbLengthPriorFactor::Create(problem.bone_lengths_mm[b],
                                          options_.limb_length_template_sigma_mm),
            nullptr, length);
      }
    }
  }

  ceres::LossFunction* limb_loss =
      losses.Get(options_.limb_length.loss, options_.limb_length.weight);
  ceres::LossFunction* imu_loss =
      losses.Get(options_.imu_orientation.loss, options_.imu_orientation.weight);
  for (int t = 0; t < num_frames; ++t) {
    const FrameObservations& frame = problem.frames[t];
    Eigen::Matrix3Xd& pose = poses[t];
    if (options_.keypoint.weight > 0.0) {
      for (int v = 0; v < num_views; ++v) {
        const Camera& camera = problem.cameras[v];
        for (int j = 0; j < num_joints; ++j) {
          const HeatmapPeak& peak = (*peaks[t])[v][j];
          if (!(peak.value > 0.0) || peak.value < options_.min_confidence ||
              !peak.pixel_in_image.allFinite()) {
            continue;
          }
          if (!camera.Project(pose.col(j)).has_value()) continue;
          ceres_problem.AddResidualBlock(
              KeypointFactor::Create(&camera, peak.pixel_in_image, options_.keypoint.sigma),
              losses.Get(options_.keypoint.loss, options_.keypoint.weight * peak.value),
              pose.col(j).data());
        }
      }
    }
    if (options_.limb_length.weight > 0.0) {
      for (int b = 0; b < skeleton.num_bones(); ++b) {
        const Bone& bone = skeleton.bones[b];
        double* parent = pose.col(bone.parent).data();
        double* child = pose.col(bone.child).data();
        if (options_.estimate_limb_lengths) {
          ceres_problem.AddResidualBlock(
              SharedLimbLengthFactor::Create(options_.limb_length.sigma), limb_loss, parent,
              child, &lengths[subject_of_frame[t]][b]);
        } else {
          ceres_problem.AddResidualBlock(
              LimbLengthFactor::Create(problem.bone_lengths_mm[b], options_.limb_length.sigma),
              limb_loss, parent, child);
        }
      }
    }
    if (options_.imu_orientation.weight > 0.0 && frame.imu_directions.cols() > 0) {
      for (int b = 0; b < skeleton.num_imu_limbs(); ++b) {
        const Eigen::Vector3d direction = frame.imu_directions.col(b);
        if (IsMissing(direction) || !(direction.norm() > 0.0)) continue;
        const Bone& limb = skeleton.imu_limbs[b];
        double* parent = pose.col(limb.parent).data();
        double* child = pose.col(limb.child).data();
        if (options_.estimate_imu_offsets) {
          ceres_problem.AddResidualBlock(
              ImuOrientationOffsetFactor::Create(direction.normalized(),
                                                 options_.imu_orientation.sigma),
              imu_loss, parent, child, offsets[b].data());
        } else {
          ceres_problem.AddResidualBlock(
              ImuOrientationFactor::Create(direction.normalized(), options_.imu_orientation.sigma),
              imu_loss, parent, child);
        }
      }
    }
  }

  // Temporal terms: σ_v Δt and σ_a Δt² in mm, Δt = gap / rate seconds.
  if (temporal) {
    ceres::LossFunction* loss = losses.Get(options_.temporal.loss, options_.temporal.weight);
    for (int t = 1; t < num_frames; ++t) {
      const int64_t gap = FrameGap(problem.frames[t - 1].info, problem.frames[t].info);
      if (gap == 0) continue;
      const double dt_s = static_cast<double>(gap) / problem.frame_rate_hz;
      if (options_.temporal_model == SequenceRefineOptions::TemporalModel::kVelocity) {
        for (int j = 0; j < num_joints; ++j) {
          ceres_problem.AddResidualBlock(
              VelocityFactor::Create(options_.temporal.sigma * dt_s), loss,
              poses[t - 1].col(j).data(), poses[t].col(j).data());
        }
        continue;
      }
      if (t + 1 >= num_frames) continue;
      const int64_t next_gap = FrameGap(problem.frames[t].info, problem.frames[t + 1].info);
      if (next_gap != gap) continue;
      for (int j = 0; j < num_joints; ++j) {
        ceres_problem.AddResidualBlock(
            AccelerationFactor::Create(options_.temporal.sigma * dt_s * dt_s), loss,
            poses[t - 1].col(j).data(), poses[t].col(j).data(), poses[t + 1].col(j).data());
      }
    }
  }

  ceres::Solver::Summary summary;
  ceres::Solve(options_.solver, &ceres_problem, &summary);
  if (!summary.IsSolutionUsable()) {
    return absl::InternalError(absl::StrCat("sequence_refine: Ceres failed: ", summary.message));
  }
  for (const Eigen::Vector4d& offset : offsets) {
    imu_offsets_.push_back(Eigen::Quaterniond(offset[3], offset[0], offset[1], offset[2]));
  }

  const double time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const SolveSummary shared = ToSolveSummary(summary, time_ms / num_frames);
  std::vector<SolveResult> results(num_frames);
  const double sigma_px = options_.keypoint.sigma;
  for (int t = 0; t < num_frames; ++t) {
    SolveResult& result = results[t];
    result.pose.joints = poses[t];
    result.pose.confidence = Eigen::VectorXd::Zero(num_joints);
    for (int j = 0; j < num_joints; ++j) {
      double sum = 0.0;
      for (int v = 0; v < num_views; ++v) {
        const HeatmapPeak& peak = (*peaks[t])[v][j];
        const std::optional<Eigen::Vector2d> pixel = problem.cameras[v].Project(poses[t].col(j));
        if (!pixel.has_value() || !(peak.value > 0.0)) continue;
        const double error = (*pixel - peak.pixel_in_image).norm();
        sum += peak.value * std::exp(-error * error / (2.0 * sigma_px * sigma_px));
      }
      result.pose.confidence[j] = num_views > 0 ? sum / num_views : 0.0;
    }
    result.summary = shared;
    if (options_.estimate_limb_lengths) {
      result.summary.estimated_bone_lengths_mm = lengths[subject_of_frame[t]];
    }
  }
  return results;
}

absl::StatusOr<std::unique_ptr<SequenceSolver>> CreateSequenceRefineSolver(
    const ConfigNode& options) {
  ORPOSE_ASSIGN_OR_RETURN(const SequenceRefineOptions parsed,
                          SequenceRefineOptions::FromConfig(options));
  return std::make_unique<SequenceRefineSolver>(parsed);
}

}  // namespace orpose
