// Ceres refinement (solvers/ceres_refine_solver.h, solvers/sequence_refine_solver.h), one
// thread, default options of each solver.
//
// BM_RefineFrame/<term>: one frame of `ceres_refine` (heatmap_extrapolate: heatmap.outside
// extrapolate) — 4 views (ring rig, 1920×1080), the
// totalcapture16 skeleton (16 joints, 15 bones, 8 IMU limbs), 64×64 Gaussian heatmaps, a seed
// with 30 mm of noise per coordinate (what a grid stage leaves). The time is a whole Solve():
// heatmap copies into the interpolators (heatmap term) or peak extraction (keypoint term),
// building the ceres::Problem and solving it. 8 frames of different poses are cycled.
//
// BM_SequenceRefine/<frames>: `sequence_refine` on a clip of that many frames (keypoint,
// limb-length, IMU and acceleration terms; SPARSE_NORMAL_CHOLESKY with SuiteSparse); 2D peaks
// with 3 px noise, seeds with 25 mm noise. Counters: ms_per_frame (whole SolveSequence divided
// by the frame count), ceres_iterations, and the MPJPE of seed and result (mm).
//
//   build/bin/bench_refine
#include <chrono>
#include <memory>
#include <random>
#include <vector>

#include "benchmark/benchmark.h"
#include "core/imu.h"
#include "io/skeleton_io.h"
#include "solvers/ceres_refine_solver.h"
#include "solvers/sequence_refine_solver.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

struct FrameScene {
  Skeleton skeleton;
  std::vector<Camera> cameras;
  std::vector<Frame> frames;
  std::vector<PoseEstimate> seeds;
  std::vector<double> bone_lengths;
};

const FrameScene& Frames() {
  static const FrameScene* scene = [] {
    auto* s = new FrameScene;
    s->skeleton = *LoadSkeletonPreset("totalcapture16");
    s->cameras = testing::RingCameras(4);
    std::mt19937_64 random(3);
    std::normal_distribution<double> noise(0.0, 30.0);
    for (int i = 0; i < 8; ++i) {
      const Eigen::Matrix3Xd truth = testing::StandingPose(
          s->skeleton, Eigen::Vector3d(-300.0 + 80.0 * i, 50.0 * i, 950.0), 0.4 * i);
      s->frames.push_back(testing::RenderFrame(s->skeleton, s->cameras, truth));
      PoseEstimate seed;
      seed.joints = truth;
      for (int j = 0; j < truth.cols(); ++j) {
        for (int r = 0; r < 3; ++r) seed.joints(r, j) += noise(random);
      }
      seed.confidence = Eigen::VectorXd::Ones(truth.cols());
      s->seeds.push_back(seed);
      if (i == 0) s->bone_lengths = BoneLengths(s->skeleton, truth);
    }
    return s;
  }();
  return *scene;
}

void BM_RefineFrame(benchmark::State& state, CeresRefineOptions::DataTerm term,
                    HeatmapOutside outside) {
  const FrameScene& scene = Frames();
  CeresRefineOptions options;
  options.data_term = term;
  options.heatmap_outside = outside;
  CeresRefineSolver solver(options);
  size_t i = 0;
  double error_sum = 0.0, iterations = 0.0;
  int64_t solves = 0;
  for (auto _ : state) {
    const size_t k = i++ % scene.frames.size();
    const PoseProblem problem{scene.skeleton, scene.cameras, scene.frames[k], scene.bone_lengths,
                              &scene.seeds[k]};
    absl::StatusOr<SolveResult> result = solver.Solve(problem);
    if (!result.ok()) {
      state.SkipWithError(std::string(result.status().message()).c_str());
      break;
    }
    benchmark::DoNotOptimize(result->pose.joints.data());
    error_sum +=
        (result->pose.joints - *scene.frames[k].ground_truth).colwise().norm().mean();
    iterations += result->summary.iterations;
    ++solves;
  }
  if (solves > 0) {
    state.counters["mpjpe_mm"] = error_sum / solves;
    state.counters["ceres_iterations"] = iterations / solves;
  }
}
BENCHMARK_CAPTURE(BM_RefineFrame, heatmap, CeresRefineOptions::DataTerm::kHeatmap,
                  HeatmapOutside::kZero)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RefineFrame, heatmap_extrapolate, CeresRefineOptions::DataTerm::kHeatmap,
                  HeatmapOutside::kExtrapolate)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RefineFrame, keypoint, CeresRefineOptions::DataTerm::kKeypoint,
                  HeatmapOutside::kZero)
    ->Unit(benchmark::kMillisecond);

struct Clip {
  std::vector<FrameObservations> frames;
  std::vector<PoseEstimate> seeds;
  std::vector<Eigen::Matrix3Xd> truth;
};

Clip MakeClip(const FrameScene& scene, int num_frames) {
  Clip clip;
  std::mt19937_64 random(5);
  std::normal_distribution<double> pixel_noise(0.0, 3.0);
  std::normal_distribution<double> seed_noise(0.0, 25.0);
  for (int t = 0; t < num_frames; ++t) {
    // A walk back and forth across the capture area, limbs swinging.
    const double x = 1500.0 * std::sin(0.004 * t);
    const Eigen::Matrix3Xd truth = testing::StandingPose(
        scene.skeleton, Eigen::Vector3d(x, 300.0 * std::cos(0.003 * t), 950.0), 0.05 * t);
    FrameObservations frame;
    frame.info.sequence = "clip";
    frame.info.frame_in_sequence = t;
    frame.peaks.resize(scene.cameras.size());
    for (size_t v = 0; v < scene.cameras.size(); ++v) {
      for (int j = 0; j < truth.cols(); ++j) {
        HeatmapPeak peak;
        peak.pixel_in_image = *scene.cameras[v].Project(truth.col(j)) +
                              Eigen::Vector2d(pixel_noise(random), pixel_noise(random));
        peak.value = 1.0;
        frame.peaks[v].push_back(peak);
      }
    }
    frame.imu_directions = ImuDirectionsFromPose(scene.skeleton, truth);
    PoseEstimate seed;
    seed.joints = truth;
    for (int j = 0; j < truth.cols(); ++j) {
      for (int r = 0; r < 3; ++r) seed.joints(r, j) += seed_noise(random);
    }
    seed.confidence = Eigen::VectorXd::Ones(truth.cols());
    clip.frames.push_back(std::move(frame));
    clip.seeds.push_back(std::move(seed));
    clip.truth.push_back(truth);
  }
  return clip;
}

double ClipMpjpe(const Clip& clip, const std::vector<Eigen::Matrix3Xd>& poses) {
  double sum = 0.0;
  for (size_t t = 0; t < poses.size(); ++t) {
    sum += (poses[t] - clip.truth[t]).colwise().norm().mean();
  }
  return sum / poses.size();
}

void BM_SequenceRefine(benchmark::State& state) {
  const FrameScene& scene = Frames();
  const int num_frames = static_cast<int>(state.range(0));
  const Clip clip = MakeClip(scene, num_frames);
  SequenceRefineSolver solver{SequenceRefineOptions()};
  const SequenceProblem problem{scene.skeleton, scene.cameras, scene.bone_lengths, clip.frames,
                                clip.seeds,          120.0};
  double total_ms = 0.0, iterations = 0.0, error = 0.0;
  int64_t solves = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<std::vector<SolveResult>> results = solver.SolveSequence(problem);
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!results.ok()) {
      state.SkipWithError(std::string(results.status().message()).c_str());
      break;
    }
    std::vector<Eigen::Matrix3Xd> poses;
    for (const SolveResult& result : *results) poses.push_back(result.pose.joints);
    error = ClipMpjpe(clip, poses);
    iterations += results->front().summary.iterations;
    ++solves;
  }
  if (solves > 0) {
    std::vector<Eigen::Matrix3Xd> seeds;
    for (const PoseEstimate& seed : clip.seeds) seeds.push_back(seed.joints);
    state.counters["ms_per_frame"] = total_ms / (solves * num_frames);
    state.counters["ceres_iterations"] = iterations / solves;
    state.counters["seed_mpjpe_mm"] = ClipMpjpe(clip, seeds);
    state.counters["mpjpe_mm"] = error;
  }
}
BENCHMARK(BM_SequenceRefine)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(3000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace
}  // namespace orpose

BENCHMARK_MAIN();
